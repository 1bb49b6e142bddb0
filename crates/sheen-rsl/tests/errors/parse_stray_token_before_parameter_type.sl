surface stray( (float Kd = 1; string name = "x")
{
    Ci = Kd * Cs;
}
