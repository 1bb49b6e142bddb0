// PRMan's RSL 2.0 resizable arrays: one error for the declaration, none
// for what is done with the array afterwards.
surface ramp(color c1 = 0, c2 = 1)
{
    color stops[];
    push(stops, c1);
    push(stops, c2);
    Ci = spline(s, stops);
}
