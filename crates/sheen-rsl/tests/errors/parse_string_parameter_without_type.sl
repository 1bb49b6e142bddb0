surface untyped(float Kd = 1;  name = "x";)
{
    Ci = Kd * Cs;
}
