/*
 * project.h — turning a 3D position into 2D texture coordinates by a
 * named projection, and texture lookups through it, with the names and
 * signatures of the Advanced RenderMan tradition:
 *
 *   spherical_projection(p, ss, tt, ds, dt)
 *       ss the longitude about z (0 to 1 from the -x axis round), tt the
 *       latitude (0 at -z, 1 at +z); ds, dt their filter widths
 *   cylindrical_projection(p, ss, tt, ds, dt)
 *       ss the angle about z as above, tt = z
 *   ProjectTo2D(projection, P, whichspace, xform, ss, tt, ds, dt)
 *       P taken to whichspace, then through xform, then projected:
 *       "st" (the surface's s, t), "planar" (x, y), "perspective"
 *       (x/z, y/z), "spherical" or "cylindrical"
 *   GetColorTextureAndAlpha(texturename, projection, P, whichspace, xform,
 *                           blur, alphachannel, alpha)
 *   GetFloatTextureAndAlpha(...)
 *       the texture looked up there, and its channel alphachannel as
 *       alpha (1 when the map has no such channel)
 *   ApplyColorTextureOver(basecolor, texturename, projection, P,
 *                         whichspace, xform, blur)
 *   ApplyFloatTextureOver(baseval, ...)
 *       the texture (its colour channels premultiplied by its 4th, alpha)
 *       composited over the base value; the base itself when texturename
 *       is ""
 *   array_to_mx(mx)
 *       the matrix whose elements, row by row, are the 16 floats of mx (a
 *       projection matrix passed as a float array parameter)
 *
 * Built into Sheen; no include directory is needed.
 */

#ifndef PROJECT_H
#define PROJECT_H 1

#include "filterwidth.h"

matrix array_to_mx(float mx[16];)
{
    return matrix(mx[0], mx[1], mx[2], mx[3], mx[4], mx[5], mx[6], mx[7],
                  mx[8], mx[9], mx[10], mx[11], mx[12], mx[13], mx[14], mx[15]);
}

void spherical_projection(point p; output float ss, tt, ds, dt;)
{
    vector V = normalize(vector(p));
    ss = (atan(ycomp(V), xcomp(V)) + PI) / (2 * PI);
    tt = 0.5 + asin(clamp(zcomp(V), -1, 1)) / PI;
    ds = filterwidth(ss);
    /* Across the seam ss jumps by 1: use the width of the shifted value. */
    if (ds > 0.5)
        ds = max(1 - ds, MINFILTWIDTH);
    dt = filterwidth(tt);
}

void cylindrical_projection(point p; output float ss, tt, ds, dt;)
{
    ss = (atan(ycomp(p), xcomp(p)) + PI) / (2 * PI);
    tt = zcomp(p);
    ds = filterwidth(ss);
    if (ds > 0.5)
        ds = max(1 - ds, MINFILTWIDTH);
    dt = filterwidth(tt);
}

void ProjectTo2D(string projection; point P; string whichspace; matrix xform;
                 output float ss, tt; output float ds, dt;)
{
    extern float s, t;
    point Pproj;
    if (projection == "st") {
        Pproj = point(s, t, 0);
    } else {
        Pproj = transform(whichspace, P);
        Pproj = transform(xform, Pproj);
    }
    if (projection == "spherical") {
        spherical_projection(Pproj, ss, tt, ds, dt);
    } else if (projection == "cylindrical") {
        cylindrical_projection(Pproj, ss, tt, ds, dt);
    } else {
        if (projection == "perspective") {
            float z = max(zcomp(Pproj), 1.0e-6);
            ss = xcomp(Pproj) / z;
            tt = ycomp(Pproj) / z;
        } else {
            /* "st" and "planar" */
            ss = xcomp(Pproj);
            tt = ycomp(Pproj);
        }
        ds = filterwidth(ss);
        dt = filterwidth(tt);
    }
}

color GetColorTextureAndAlpha(string texturename; string projection; point P; string whichspace;
                              matrix xform; float blur; uniform float alphachannel;
                              output float alpha;)
{
    float ss, tt, ds, dt;
    ProjectTo2D(projection, P, whichspace, xform, ss, tt, ds, dt);
    alpha = float texture(texturename[alphachannel], ss, tt, "blur", blur, "fill", 1);
    return color texture(texturename, ss, tt, "blur", blur);
}

float GetFloatTextureAndAlpha(string texturename; string projection; point P; string whichspace;
                              matrix xform; float blur; uniform float alphachannel;
                              output float alpha;)
{
    float ss, tt, ds, dt;
    ProjectTo2D(projection, P, whichspace, xform, ss, tt, ds, dt);
    alpha = float texture(texturename[alphachannel], ss, tt, "blur", blur, "fill", 1);
    return float texture(texturename, ss, tt, "blur", blur);
}

color ApplyColorTextureOver(color basecolor; string texturename; string projection; point P;
                            string whichspace; matrix xform; float blur;)
{
    color C = basecolor;
    if (texturename != "") {
        float alpha;
        color Ct = GetColorTextureAndAlpha(texturename, projection, P, whichspace, xform, blur, 3, alpha);
        C = Ct + (1 - alpha) * basecolor;
    }
    return C;
}

float ApplyFloatTextureOver(float baseval; string texturename; string projection; point P;
                            string whichspace; matrix xform; float blur;)
{
    float v = baseval;
    if (texturename != "") {
        float alpha;
        float vt = GetFloatTextureAndAlpha(texturename, projection, P, whichspace, xform, blur, 1, alpha);
        v = vt + (1 - alpha) * baseval;
    }
    return v;
}

#endif /* PROJECT_H */
