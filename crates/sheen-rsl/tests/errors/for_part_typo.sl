// A stray token in a part of a `for` header is one error: the rest of the
// part is skipped to its `;`, and the other parts and the body are read.
surface s()
{
    uniform float i;
    float x = 0;
    for (i = 0 0; i < 3; i += 1) {
        x += i;
    }
    for (i = 0; i < 3 3; i += 1)
        x += i;
    Ci = x;
}
