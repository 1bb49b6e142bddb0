// A misspelt type is one error; the variables it declares are not
// reported again where they are used.
surface s()
{
    colr c = 0, d;
    flot a[3];
    c += 1;
    d = c * a[1];
    Ci = c + d;
}
