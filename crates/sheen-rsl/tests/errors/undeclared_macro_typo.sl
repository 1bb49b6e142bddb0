// The header defines MINFILTWIDTH; the shader spells it MINFILTERWIDTH.
#define MINFILTWIDTH 1.0e-6
#define filterwidth(x) max(abs(Du(x)*du) + abs(Dv(x)*dv), MINFILTWIDTH)

surface plank(float frequency = 20)
{
    float swidth = max(filterwidth(s), MINFILTERWIDTH) * frequency;
    Ci = swidth;
}
