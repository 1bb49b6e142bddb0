/*
 * rmannotes.h — the pattern helpers of Steve May's RManNotes tutorial
 * (1995), which many public shaders include as "rmannotes.sl" or
 * "rmannotes.h", with the names and meanings it gives them:
 *
 *   pulse(a, b, fuzz, x)       1 on [a, b], rising and falling over fuzz
 *                              (smoothstep up before a, down before b)
 *   boxstep(a, b, x)           0 below a, 1 above b, linear between
 *   repeat(x, freq)            x * freq wrapped into [0, 1): the place
 *                              within a tile
 *   whichtile(x, freq)         floor(x * freq): which tile
 *   odd(x), even(x)            whether a whole number is odd / even
 *   rotate2d(x, y, rad, ox, oy, rx, ry)
 *                              (rx, ry) = (x, y) turned by rad radians
 *                              about (ox, oy)
 *   topolar2d(x, y, r, theta)  (r, theta) = (x, y) in polar form
 *   intersection(a, b), union(a, b), difference(a, b), complement(a)
 *                              the fuzzy-set operations on layer masks in
 *                              [0, 1]: a*b, a+b-a*b, a-a*b, 1-a
 *   blend(a, b, x), lerp(a, b, x)
 *                              a*(1-x) + b*x
 *   udn(x, lo, hi), udn2(x, y, lo, hi)
 *                              noise stretched (smoothstep .25..75) onto
 *                              [lo, hi]
 *   snoise(x), snoise2(x, y), filterwidth(x), filterwidth_point(p),
 *   MINFILTERWIDTH             as noises.h and filterwidth.h give them
 *
 * Built into Sheen; no include directory is needed.
 */

#ifndef RMANNOTES_H
#define RMANNOTES_H 1

#include "filterwidth.h"
#include "noises.h"

/* patterns.h's pulse(a, b, x) is the hard-edged one; this is RManNotes'. */
float pulse(float a, b, fuzz, x)
{
    return smoothstep(a - fuzz, a, x) - smoothstep(b - fuzz, b, x);
}

#define boxstep(a, b, x) clamp(((x) - (a)) / ((b) - (a)), 0, 1)
#define repeat(x, freq) mod((x) * (freq), 1.0)
#define whichtile(x, freq) floor((x) * (freq))
#define odd(x) (mod((x), 2) == 1)
#define even(x) (mod((x), 2) == 0)

#define rotate2d(x, y, rad, ox, oy, rx, ry) \
    rx = ((x) - (ox)) * cos(rad) - ((y) - (oy)) * sin(rad) + (ox); \
    ry = ((x) - (ox)) * sin(rad) + ((y) - (oy)) * cos(rad) + (oy)

#define topolar2d(x, y, r, theta) \
    r = sqrt((x) * (x) + (y) * (y)); \
    theta = atan((y), (x))

#define intersection(a, b) ((a) * (b))
#define union(a, b) ((a) + (b) - (a) * (b))
#define difference(a, b) ((a) - (a) * (b))
#define complement(a) (1 - (a))

#define blend(a, b, x) ((a) * (1 - (x)) + (b) * (x))
#define lerp(a, b, x) ((a) * (1 - (x)) + (b) * (x))

#define udn(x, lo, hi) (smoothstep(.25, .75, noise(x)) * ((hi) - (lo)) + (lo))
#define udn2(x, y, lo, hi) (smoothstep(.25, .75, noise(x, y)) * ((hi) - (lo)) + (lo))

#endif
