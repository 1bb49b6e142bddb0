surface lost_if()
{
    color c = Cs;
    (s > 0.5) {
        c = 1;
    } else {
        c *= 0.5;
    }
    for for (uniform float i = 0; i < 2; i += 1)
        c *= 0.9;
    Ci = c;
}
