surface doubled(float float Kd = 1; float Ks = 2)
{
    float a[3] = = {1, 2, 3};
    float b[3] = {1, , 3};
    Ci = Kd * Ks * (a[0] + b[2]);
}
