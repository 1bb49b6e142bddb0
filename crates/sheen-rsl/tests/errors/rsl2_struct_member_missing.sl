struct Mat {
    float Kd = 0.5, Ks = 0.5;
};

surface usesmat()
{
    Mat m;
    m->Kx = 1;
    Ci = m->Kd;
}
