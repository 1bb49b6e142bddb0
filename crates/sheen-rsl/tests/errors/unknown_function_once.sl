// A DSO shadeop called three times: one error.
surface glow(float Kd = 1)
{
    color a = rayserver_indirect(P, N);
    color b = rayserver_indirect(P, -N);
    Ci = Kd * (a + b + rayserver_indirect(P, I));
}
