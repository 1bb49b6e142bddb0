surface lens(float scale = 1)
{
    color seen = visibility(P, point "camera" (0, 0, 0));
    Ci = scale * seen;
}
