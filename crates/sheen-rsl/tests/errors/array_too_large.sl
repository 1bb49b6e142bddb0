// An array too large to shade is one error at its size, not an allocation
// failure when the shader runs.
surface s(float table[100000] = {1})
{
    float a[1000000000];
    float b[65536];
    a[0] = 1;
    Ci = a[0] + b[1];
}
