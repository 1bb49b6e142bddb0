/*
 * noises.h — signed, filtered and fractal noises and cellular (Voronoi)
 * noise, with the names and signatures of the Advanced RenderMan
 * tradition:
 *
 *   snoise(p), snoise2(x, y), snoisexy(x, y), vsnoise(p)
 *                               noise remapped to [-1, 1] (vsnoise a vector)
 *   filteredsnoise(p, width), filteredvsnoise(p, width)
 *                               signed noise fading to 0, its average, as
 *                               the filter width nears its feature size 1
 *   filterednoise(p, width)     the same for noise, fading to 0.5
 *   fBm(p, filtwidth, octaves, lacunarity, gain)
 *                               fractional Brownian motion: the sum over
 *                               octaves of gain^i filteredsnoise(p lac^i)
 *   vfBm(...)                   the same with vector noise
 *   turbulence(...)             the same summing |snoise| (filteredabs)
 *   VLNoise(p, scale), filteredVLNoise(p, fwidth, scale), VLfBm(...)
 *                               Musgrave's variable-lacunarity (distorted)
 *                               noise: snoise at p displaced by vsnoise
 *   fBm_default(p), vfBm_default(p), turbulence_default(p),
 *   VLfBm_default(p), turb(p)   4 octaves, lacunarity 2, gain 0.5, width
 *                               filterwidthp(p)
 *   voronoi_f1_3d(P, jitter, f1, pos1)
 *   voronoi_f1f2_3d(P, jitter, f1, pos1, f2, pos2)
 *   voronoi_f1_2d(ss, tt, jitter, f1, spos1, tpos1)
 *   voronoi_f1f2_2d(ss, tt, jitter, f1, spos1, tpos1, f2, spos2, tpos2)
 *                               Worley's cell noise: distances to, and
 *                               positions of, the nearest (and second
 *                               nearest) of one feature point per unit
 *                               cell, jittered from the cell centre by
 *                               up to jitter/2
 *
 * Built into Sheen; no include directory is needed.
 */

#ifndef NOISES_H
#define NOISES_H 1

#include "filterwidth.h"
#include "patterns.h"

#ifndef snoise
#define snoise(p) (2 * (float noise(p)) - 1)
#endif
#ifndef snoise2
#define snoise2(x, y) (2 * (float noise(x, y)) - 1)
#endif
#ifndef snoisexy
#define snoisexy(x, y) (2 * (float noise(x, y)) - 1)
#endif
#ifndef vsnoise
#define vsnoise(p) (2 * (vector noise(p)) - 1)
#endif

#define filteredsnoise(p, width) (snoise(p) * (1 - smoothstep(0.2, 0.75, width)))
#define filteredvsnoise(p, width) (vsnoise(p) * (1 - smoothstep(0.2, 0.75, width)))
#define filterednoise(p, width) \
    (0.5 + ((float noise(p)) - 0.5) * (1 - smoothstep(0.2, 0.75, width)))

float fBm(point p; float filtwidth; uniform float octaves, lacunarity, gain)
{
    varying float sum = 0;
    varying point pp = p;
    varying float fw = filtwidth;
    uniform float amp = 1;
    uniform float i;
    for (i = 0; i < octaves; i += 1) {
        sum += amp * filteredsnoise(pp, fw);
        amp *= gain;
        pp *= lacunarity;
        fw *= lacunarity;
    }
    return sum;
}

vector vfBm(point p; float filtwidth; uniform float octaves, lacunarity, gain)
{
    varying vector sum = 0;
    varying point pp = p;
    varying float fw = filtwidth;
    uniform float amp = 1;
    uniform float i;
    for (i = 0; i < octaves; i += 1) {
        sum += amp * filteredvsnoise(pp, fw);
        amp *= gain;
        pp *= lacunarity;
        fw *= lacunarity;
    }
    return sum;
}

float turbulence(point p; float filtwidth; uniform float octaves, lacunarity, gain)
{
    varying float sum = 0;
    varying point pp = p;
    varying float fw = filtwidth;
    uniform float amp = 1;
    uniform float i;
    for (i = 0; i < octaves; i += 1) {
        sum += amp * filteredabs(filteredsnoise(pp, fw), fw);
        amp *= gain;
        pp *= lacunarity;
        fw *= lacunarity;
    }
    return sum;
}

#define VLNoise(Pt, scale) (snoise(vsnoise(Pt) * (scale) + (Pt)))
#define filteredVLNoise(Pt, fwidth, scale) \
    (filteredsnoise(vsnoise(Pt) * (scale) + (Pt), (fwidth)))

float VLfBm(point p; float filtwidth; uniform float octaves, lacunarity, gain, scale)
{
    varying float sum = 0;
    varying point pp = p;
    varying float fw = filtwidth;
    uniform float amp = 1;
    uniform float i;
    for (i = 0; i < octaves; i += 1) {
        sum += amp * filteredVLNoise(pp, fw, scale);
        amp *= gain;
        pp *= lacunarity;
        fw *= lacunarity;
    }
    return sum;
}

#define fBm_default(p) fBm(p, filterwidthp(p), 4, 2, 0.5)
#define vfBm_default(p) vfBm(p, filterwidthp(p), 4, 2, 0.5)
#define turbulence_default(p) turbulence(p, filterwidthp(p), 4, 2, 0.5)
#define VLfBm_default(p) VLfBm(p, filterwidthp(p), 4, 2, 0.5, 1.0)

float turb(point p)
{
    return turbulence(p, filterwidthp(p), 4, 2, 0.5);
}

/* One feature point per unit cell, at the cell centre moved by
 * jitter * (cellnoise - 0.5) on each axis; the 27 cells around P are
 * searched. Distances are Euclidean. */
void voronoi_f1f2_3d(point P; float jitter;
                     output float f1; output point pos1;
                     output float f2; output point pos2;)
{
    point thiscell = point(floor(xcomp(P)) + 0.5, floor(ycomp(P)) + 0.5, floor(zcomp(P)) + 0.5);
    f1 = 1000;
    f2 = 1000;
    pos1 = thiscell;
    pos2 = thiscell;
    uniform float i, j, k;
    for (i = -1; i <= 1; i += 1) {
        for (j = -1; j <= 1; j += 1) {
            for (k = -1; k <= 1; k += 1) {
                point testcell = thiscell + vector(i, j, k);
                point pos = testcell + jitter * (vector cellnoise(testcell) - 0.5);
                float d = distance(pos, P);
                if (d < f1) {
                    f2 = f1;
                    pos2 = pos1;
                    f1 = d;
                    pos1 = pos;
                } else if (d < f2) {
                    f2 = d;
                    pos2 = pos;
                }
            }
        }
    }
}

void voronoi_f1_3d(point P; float jitter; output float f1; output point pos1;)
{
    float f2;
    point pos2;
    voronoi_f1f2_3d(P, jitter, f1, pos1, f2, pos2);
}

/* The same in the plane, one feature point per unit square of (ss, tt),
 * the 9 squares around (ss, tt) searched. */
void voronoi_f1f2_2d(float ss, tt; float jitter;
                     output float f1; output float spos1, tpos1;
                     output float f2; output float spos2, tpos2;)
{
    float sthiscell = floor(ss) + 0.5, tthiscell = floor(tt) + 0.5;
    f1 = 1000;
    f2 = 1000;
    spos1 = sthiscell;
    tpos1 = tthiscell;
    spos2 = sthiscell;
    tpos2 = tthiscell;
    uniform float i, j;
    for (i = -1; i <= 1; i += 1) {
        for (j = -1; j <= 1; j += 1) {
            float stestcell = sthiscell + i, ttestcell = tthiscell + j;
            vector jit = jitter * (vector cellnoise(stestcell, ttestcell) - 0.5);
            float spos = stestcell + xcomp(jit), tpos = ttestcell + ycomp(jit);
            float d = sqrt((spos - ss) * (spos - ss) + (tpos - tt) * (tpos - tt));
            if (d < f1) {
                f2 = f1;
                spos2 = spos1;
                tpos2 = tpos1;
                f1 = d;
                spos1 = spos;
                tpos1 = tpos;
            } else if (d < f2) {
                f2 = d;
                spos2 = spos;
                tpos2 = tpos;
            }
        }
    }
}

void voronoi_f1_2d(float ss, tt; float jitter; output float f1; output float spos1, tpos1;)
{
    float f2, spos2, tpos2;
    voronoi_f1f2_2d(ss, tt, jitter, f1, spos1, tpos1, f2, spos2, tpos2);
}

#endif /* NOISES_H */
