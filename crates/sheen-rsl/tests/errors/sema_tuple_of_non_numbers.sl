surface lost_name()
{
    normal Nf = (normalize(N), I);
    Ci = diffuse(Nf);
}
