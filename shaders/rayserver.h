/*
 * rayserver.h — the ray server calls of the BMRT era, for shaders written
 * to use them. BMRT's rayserver() let a renderer without ray tracing ask
 * another one to trace; Sheen traces itself, so trace(), visibility(),
 * rayhittest(), fulltrace(), raylevel() and isshadowray() are built in
 * and this header only adds the rayserver names, as thin wrappers:
 *
 *   color rayserver(point from; vector dir)          the colour seen: trace
 *   float rayserver(point from; vector dir; output point Phit;
 *                   output normal Nhit)              rayhittest: distance
 *   float rayserver(point from; vector dir; output color Chit;
 *                   output float hitdist; output point Phit;
 *                   output normal Nhit; output point Pmiss;
 *                   output vector Rmiss)             fulltrace
 *   color rayserver_indirect(point P; vector N)      indirect diffuse light
 *   worldp(p), worldv(v)                             to world space
 *
 * As with BMRT's, positions and directions given to rayserver are in
 * world space (those returned are too). The geometry rays can see is
 * what Attribute "visibility" makes visible. Built into Sheen; no include
 * directory is needed.
 */

#ifndef RAYSERVER_H
#define RAYSERVER_H 1

#ifndef worldp
#define worldp(p) transform("world", p)
#endif
#ifndef worldv
#define worldv(v) vtransform("world", v)
#endif

color rayserver(point from; vector dir;)
{
    return trace(transform("world", "current", from), vtransform("world", "current", dir));
}

float rayserver(point from; vector dir; output point Phit; output normal Nhit;)
{
    point ph;
    normal nh;
    float d = rayhittest(transform("world", "current", from), vtransform("world", "current", dir), ph, nh);
    Phit = transform("world", ph);
    Nhit = ntransform("world", nh);
    return d;
}

float rayserver(point from; vector dir; output color Chit; output float hitdist;
                output point Phit; output normal Nhit; output point Pmiss; output vector Rmiss;)
{
    point ph, pm;
    normal nh;
    vector rm;
    float r = fulltrace(transform("world", "current", from), vtransform("world", "current", dir),
                        Chit, hitdist, ph, nh, pm, rm);
    Phit = transform("world", ph);
    Nhit = ntransform("world", nh);
    Pmiss = transform("world", pm);
    Rmiss = vtransform("world", rm);
    return r;
}

/* The cosine-weighted average of the light arriving over the hemisphere
 * about N (world space), with 16 rays a point. */
color rayserver_indirect(point P; vector N;)
{
    return indirectdiffuse(transform("world", "current", P),
                           normalize(ntransform("world", "current", normal(N))), 16);
}

#endif /* RAYSERVER_H */
