// A `{` forgotten after `else` lets the `}` meant for it end the shader:
// the statements after it are one error, not one per statement. A real
// file-scope variable after a definition is still its own error.
float half(float x) { return x / 2; }
float g = 1;
surface s()
{
    color c = 1;
    if (s > 0.5) {
        c = 0;
    } else
        c *= 0.5;
    }
    normal Nf = faceforward(normalize(N), I);
    float k = 2;
    Ci = c * diffuse(Nf) * k;
}
