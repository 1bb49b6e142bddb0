surface s(float k[2.5] = {1, 2})
{
    float a[2 * 0.5 + 0.25];
    a[0] = k[1];
    Ci = a[0];
}
