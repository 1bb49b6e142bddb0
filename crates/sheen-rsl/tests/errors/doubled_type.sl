// A type word doubled (or a detail after the type) is one error each, and
// the variable is still declared: its uses are not reported.
surface s()
{
    color color c = 1;
    float uniform k = 2;
    c *= k;
    Ci = c;
}
