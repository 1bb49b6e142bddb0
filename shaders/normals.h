/*
 * normals.h — PRMan's helper for the normal to shade with, as its shaders
 * include it from the renderer's shader directory:
 *
 *   shadingnormal(N)   N normalized, and turned toward the viewer (faced
 *                      forward against I) when the surface is two-sided or
 *                      the point is shaded for a ray; a one-sided surface
 *                      seen by the camera keeps its own side
 *
 * Built into Sheen; no include directory is needed.
 */

#ifndef NORMALS_H
#define NORMALS_H 1

normal shadingnormal(normal Nn)
{
    normal unit = normalize(Nn);
    uniform float sides = 2, depth = 0;
    attribute("Sides", sides);
    rayinfo("depth", depth);
    return (sides == 2 || depth > 0) ? faceforward(unit, I, unit) : unit;
}

#endif
