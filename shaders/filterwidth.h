/*
 * filterwidth.h — estimates of how much a value changes across one
 * micropolygon, for antialiasing patterns by hand, with the names the
 * Advanced RenderMan book (Apodaca & Gritz, 2000) made conventional:
 *
 *   MINFILTWIDTH                   the smallest width returned (also spelt
 *                                  MINFILTERWIDTH, as older files do)
 *   filterwidth(x)                 width of a float across the shading
 *                                  sample: |dx/du du| + |dx/dv dv|
 *   filterwidthp(p)                width of a point: sqrt(area(p))
 *   filterwidth_point(p)           the older name of filterwidthp
 *   fadeout(g, g_avg, featuresize, fwidth)
 *                                  g blended toward its average g_avg as
 *                                  the filter width nears the feature size
 *
 * Each width is at least MINFILTWIDTH, so dividing by it is safe. Built
 * into Sheen; no include directory is needed.
 */

#ifndef FILTERWIDTH_H
#define FILTERWIDTH_H 1

#ifndef MINFILTWIDTH
#define MINFILTWIDTH 1.0e-6
#endif
#ifndef MINFILTERWIDTH
#define MINFILTERWIDTH MINFILTWIDTH
#endif

/* The square root of MINFILTWIDTH: a floor for single derivatives. */
#ifndef MINDERIV
#define MINDERIV 0.001
#endif

#define filterwidth(x) max(abs(Du(x) * du) + abs(Dv(x) * dv), MINFILTWIDTH)
#define filterwidthp(p) max(sqrt(area(p)), MINFILTWIDTH)
#define filterwidth_point(p) filterwidthp(p)

/* Fades g to g_avg while the filter width goes from a fifth to three
 * fifths of the feature size: past that the feature cannot be shown. */
#define fadeout(g, g_avg, featuresize, fwidth) \
    mix(g, g_avg, smoothstep(0.2, 0.6, (fwidth) / (featuresize)))

#endif /* FILTERWIDTH_H */
