surface fixedpush()
{
    float a[2] = {1, 2};
    push(a, 3);
    Ci = a[0];
}
