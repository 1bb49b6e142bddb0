surface untyped_array()
{
    a[3] = {1, 2, 3};
    Ci = a[0] + a[2];
}
