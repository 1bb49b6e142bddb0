/*
 * displace.h — displacement and bump mapping in one call, as in the
 * Advanced RenderMan tradition:
 *
 *   normal Displace(vector dir; string space; float amp; float truedisp)
 *
 * moves the surface by amp units of `space` (e.g. "shader", "world")
 * along dir (usually normalize(N)). With truedisp = 1 P itself moves
 * (true displacement); with 0 only the normal changes (bump mapping), and
 * values between split the two. Returns the new unit normal, to assign to
 * N. Built into Sheen; no include directory is needed.
 */

#ifndef DISPLACE_H
#define DISPLACE_H 1

normal Displace(vector dir; string space; float amp; float truedisp;)
{
    extern point P;
    float spacescale = length(vtransform(space, dir));
    vector Ndisp = dir * (amp / max(spacescale, 1e-6));
    P += truedisp * Ndisp;
    return normalize(calculatenormal(P + (1 - truedisp) * Ndisp));
}

#endif /* DISPLACE_H */
