// A header's `#define sqr(x) ((x)*(x))` turns the local function below
// into `float ((float x)*(float x)) {`: one error, naming the macro.
#define sqr(x) ((x)*(x))

float spread(float a, b)
{
    float sqr (float x) { return x*x; }
    return sqr(a) + sqr(b);
}

surface s() { Ci = spread(s, t); }
