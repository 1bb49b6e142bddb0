surface lens(float scale = 1)
{
    color hit = 0;
    float dist = 0;
    point ph = 0, pm = 0;
    normal nh = 0;
    vector rm = 0;
    float found = fulltrace(P, I, hit, dist, ph, nh, pm, rm);
    Ci = scale * hit * found;
}
