/*
 * patterns.h — box-filtered (antialiased) versions of the pattern
 * primitives, and tiling helpers, with the names and signatures of the
 * Advanced RenderMan tradition. "Filtered" means: the average of the
 * function over an interval of width dx centred on x, in closed form.
 *
 *   sqr(x)                                   x*x
 *   filteredstep(edge, x, dx)                box-filtered step(edge, x)
 *   filteredabs(x, dx)                       box-filtered abs(x)
 *   filteredsmoothstep(e0, e1, x, dx)        box-filtered smoothstep
 *   pulse(e0, e1, x)                         1 on [e0, e1), else 0
 *   filteredpulse(e0, e1, x, dx)             box-filtered pulse
 *   pulsetrain(edge, period, x)              1 on [edge, period) of each
 *                                            period, 0 on [0, edge)
 *   filteredpulsetrain(edge, period, x, dx)  box-filtered pulsetrain
 *   smoothpulse(e0, e1, e2, e3, x)           rises over [e0,e1], falls
 *                                            over [e2,e3]
 *   filteredsmoothpulse(e0..e3, x, dx)       box-filtered smoothpulse
 *   smoothpulsetrain(e0..e3, period, x)      smoothpulse repeated
 *   varyEach(C, index, hue, sat, lum)        C varied per index
 *   tilepattern(ss, tt, ds, dt, groovewidth, grooveheight,
 *               swhichtile, twhichtile, stile, ttile)
 *                                            1 on tiles, 0 in grooves
 *   basicbrick(x, y, tilewidth, tileheight, rowstagger, rowstaggervary,
 *              jaggedfreq, jaggedamp, column, row, xtile, ytile)
 *                                            which brick, and where in it
 *
 * Built into Sheen; no include directory is needed.
 */

#ifndef PATTERNS_H
#define PATTERNS_H 1

#include "filterwidth.h"

float sqr(float x)
{
    return x * x;
}

/* The fraction of [x - dx/2, x + dx/2] lying past edge. */
float filteredstep(float edge, x, dx)
{
    float w = max(abs(dx), MINFILTWIDTH);
    return clamp((x + w / 2 - edge) / w, 0, 1);
}

float filteredstep(float edge, x)
{
    return filteredstep(edge, x, filterwidth(x));
}

/* abs(t) integrates to t*|t|/2. */
float filteredabs(float x, dx)
{
    float w = max(abs(dx), MINFILTWIDTH);
    float a = x - w / 2, b = x + w / 2;
    return (b * abs(b) - a * abs(a)) / (2 * w);
}

/* smoothstep over a unit ramp, 3t^2 - 2t^3, integrates to t^3 - t^4/2
 * on [0,1]; below it the integral is 0, above it t - 1/2. */
float sheen_smoothstep_integral(float t)
{
    float r;
    if (t <= 0)
        r = 0;
    else if (t >= 1)
        r = t - 0.5;
    else
        r = t * t * t * (1 - t / 2);
    return r;
}

float filteredsmoothstep(float e0, e1, x, dx)
{
    float w = max(abs(dx), MINFILTWIDTH);
    float span = e1 - e0;
    float r;
    if (abs(span) < MINFILTWIDTH)
        r = filteredstep(e0, x, w);
    else
        r = span * (sheen_smoothstep_integral((x + w / 2 - e0) / span)
                    - sheen_smoothstep_integral((x - w / 2 - e0) / span)) / w;
    return r;
}

float pulse(float edge0, edge1, x)
{
    return step(edge0, x) - step(edge1, x);
}

/* The length of [x - dx/2, x + dx/2] inside [edge0, edge1], over dx. */
float filteredpulse(float edge0, edge1, x, dx)
{
    float w = max(abs(dx), MINFILTWIDTH);
    float a = x - w / 2, b = x + w / 2;
    return max(0, min(b, edge1) - max(a, edge0)) / w;
}

float pulsetrain(float edge, period, x)
{
    return pulse(edge, period, mod(x, period));
}

/* With the period scaled to 1 and e = edge/period, the train integrates
 * from 0 to t to (1 - e) floor(t) + max(0, t - floor(t) - e). */
float sheen_pulsetrain_integral(float t, e)
{
    float f = floor(t);
    return (1 - e) * f + max(0, t - f - e);
}

float filteredpulsetrain(float edge, period, x, dx)
{
    float w = max(abs(dx), MINFILTWIDTH) / period;
    float a = x / period - w / 2;
    float e = edge / period;
    return (sheen_pulsetrain_integral(a + w, e) - sheen_pulsetrain_integral(a, e)) / w;
}

float smoothpulse(float e0, e1, e2, e3, x)
{
    return smoothstep(e0, e1, x) - smoothstep(e2, e3, x);
}

float filteredsmoothpulse(float e0, e1, e2, e3, x, dx)
{
    return filteredsmoothstep(e0, e1, x, dx) - filteredsmoothstep(e2, e3, x, dx);
}

float smoothpulsetrain(float e0, e1, e2, e3, period, x)
{
    return smoothpulse(e0, e1, e2, e3, mod(x, period));
}

/* Cin with its hue moved by up to +-varyhue/2 and its saturation and
 * lightness scaled by up to 1 +- vary/2, by amounts fixed for each index
 * (cell noise), so every tile or plank gets its own shade. */
color varyEach(color Cin; float index, varyhue, varysat, varylum;)
{
    color Chsl = ctransform("rgb", "hsl", Cin);
    float h = comp(Chsl, 0), sat = comp(Chsl, 1), lum = comp(Chsl, 2);
    h += varyhue * (float cellnoise(index + 3) - 0.5);
    sat *= 1 - varysat * (float cellnoise(index - 14) - 0.5);
    lum *= 1 - varylum * (float cellnoise(index + 37) - 0.5);
    h = mod(h, 1);
    return ctransform("hsl", "rgb", color(h, clamp(sat, 0, 1), clamp(lum, 0, 1)));
}

/* Unit tiles in (ss, tt) separated by grooves of the given widths (in tile
 * units, centred on the integer lines). Returns 1 on a tile, 0 in a
 * groove, box-filtered by (ds, dt); gives which tile (its integer
 * coordinates) and where in it (0 to 1). */
float tilepattern(float ss, tt, ds, dt;
                  float groovewidth, grooveheight;
                  output float swhichtile, twhichtile;
                  output float stile, ttile;)
{
    swhichtile = floor(ss);
    twhichtile = floor(tt);
    stile = ss - swhichtile;
    ttile = tt - twhichtile;
    return filteredpulsetrain(groovewidth, 1, ss + groovewidth / 2, ds)
         * filteredpulsetrain(grooveheight, 1, tt + grooveheight / 2, dt);
}

/* Bricks tilewidth by tileheight, each row shifted by rowstagger bricks
 * (plus up to rowstaggervary/2 at random per row), the vertical joints
 * wobbled by jaggedamp (in brick widths) at jaggedfreq. Gives the brick's
 * column and row and the point's place in it, xtile and ytile in [0,1). */
void basicbrick(float x, y;
                uniform float tilewidth, tileheight;
                uniform float rowstagger, rowstaggervary;
                uniform float jaggedfreq, jaggedamp;
                output float column, row;
                output float xtile, ytile;)
{
    point PP;
    float scoord = x, tcoord = y;
    if (jaggedamp != 0) {
        PP = point(x, y, 0) * jaggedfreq;
        scoord += jaggedamp * (2 * float noise(PP) - 1);
        tcoord += jaggedamp * (2 * float noise(PP - 10) - 1);
    }
    ytile = tcoord / tileheight;
    row = floor(ytile);
    ytile -= row;
    xtile = scoord / tilewidth + rowstagger * row
          + rowstaggervary * (float cellnoise(row, 0.5) - 0.5);
    column = floor(xtile);
    xtile -= column;
}

#endif /* PATTERNS_H */
