// PRMan's RSL 2.0 resizable arrays: a list of stops grown with `push`,
// read by `spline` with the length it has at run time.
surface rampstops(color c1 = 0, c2 = 1)
{
    color stops[];
    push(stops, c1);
    push(stops, c1);
    push(stops, c2);
    push(stops, c2);
    Ci = spline(s, stops);
}
