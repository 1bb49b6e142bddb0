// A name the header was expected to define, used twice: one error.
surface screen(float frequency = 20)
{
    float swidth = max(abs(Du(s) * du) + abs(Dv(s) * dv), MINFILTERWIDTH) * frequency;
    float twidth = max(abs(Du(t) * du) + abs(Dv(t) * dv), MINFILTERWIDTH) * frequency;
    Ci = swidth + twidth;
}
