surface misspelt(colr tint = 1; float Ks = 0.5)
{
    Ci = tint * Ks;
}
