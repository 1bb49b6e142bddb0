surface untyped(Kd = 1; float Ks = 0.5)
{
    Ci = Kd * Ks * Cs;
}
