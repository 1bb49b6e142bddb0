// The `{` of a shader's body forgotten: one error, not one for every
// statement of the body left at file scope. The next definition is read.
surface s(float Kd = 1;)
    float a[3] = {1, 2, 3};
    color c = 0;
    uniform float i;
    for (i = 0; i < 3; i += 1) {
        c += a[i] * Cs;
    }
    Ci = Kd * c;
}

float half(float x) { return x / 2 }
