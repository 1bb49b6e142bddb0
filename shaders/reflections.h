/*
 * reflections.h — reflections from maps or rays, with the names and
 * parameter conventions of the Advanced RenderMan tradition:
 *
 *   ReflMap(reflname, P, blur, alpha)
 *       a planar reflection map (a picture rendered from the mirrored
 *       camera) looked up where P falls on the screen
 *   Environment(envname, envspace, envrad, P, R, blur, alpha)
 *       an environment map looked up along R, taken in envspace; when
 *       envrad is not 0 the map is treated as a sphere of that radius
 *       about envspace's origin (so nearby reflections shift with P)
 *       rather than as infinitely far; envname "raytrace" traces R
 *   RayTrace(P, R, Kr, blur, jitter, nsamples, alpha)
 *       the colour seen along R, averaged over nsamples rays spread over
 *       a cone of blur radians (jitter 0 to 1 randomises them)
 *   SampleEnvironment(P, R, Kr, blur, ENVPARAMS...)
 *       Kr times whichever of those envname asks for: "" none,
 *       "raytrace" rays, else a map (a reflection map when envspace is
 *       "NDC", an environment map otherwise)
 *   ENVPARAMS, DECLARE_ENVPARAMS, DECLARE_DEFAULTED_ENVPARAMS
 *       the shader parameters envname, envspace, envrad, rayjitter,
 *       raysamples: passed on, declared, declared with defaults
 *       ("", "world", 100, 0, 1)
 *
 * alpha is the coverage found (1 where a map or a ray gave colour).
 * Built into Sheen; no include directory is needed.
 */

#ifndef REFLECTIONS_H
#define REFLECTIONS_H 1

#include "raysphere.h"

color ReflMap(string reflname; point P; float blur; output float alpha;)
{
    point Pndc = transform("NDC", P);
    float x = xcomp(Pndc), y = ycomp(Pndc);
    alpha = float texture(reflname[3], x, y, "blur", blur, "fill", 1);
    return color texture(reflname, x, y, "blur", blur);
}

color RayTrace(point P; vector Rdir; float Kr, blur, jitter; uniform float nsamples; output float alpha;)
{
    color C = 0;
    alpha = 0;
    if (Kr > 0.0001) {
        vector R = normalize(Rdir);
        uniform float n = max(1, nsamples);
        if (n <= 1 || blur <= 0) {
            C = trace(P, R);
        } else {
            /* Directions over the cone of half-angle blur about R. */
            vector X = normalize(R ^ (abs(xcomp(R)) < 0.9 ? vector(1, 0, 0) : vector(0, 1, 0)));
            vector Y = R ^ X;
            uniform float i;
            for (i = 0; i < n; i += 1) {
                float a = 2 * PI * (i + 0.5 + jitter * (random() - 0.5)) / n;
                float r = tan(blur) * sqrt((i + 0.5) / n);
                C += trace(P, normalize(R + r * (cos(a) * X + sin(a) * Y)));
            }
            C /= n;
        }
        alpha = 1;
    }
    return C;
}

color Environment(string envname, envspace; uniform float envrad;
                  point P; vector R; float blur; output float alpha;)
{
    color C = 0;
    alpha = 0;
    if (envname == "raytrace") {
        C = RayTrace(P, R, 1, blur, 0, 1, alpha);
    } else if (envname != "") {
        vector Rsp = normalize(vtransform(envspace, normalize(R)));
        if (envrad != 0) {
            point Psp = transform(envspace, P);
            float t0, t1;
            if (raysphere(Psp, Rsp, envrad, 1.0e-4, t0, t1) > 0)
                Rsp = vector(Psp + t0 * Rsp);
        }
        alpha = float environment(envname[3], Rsp, "blur", blur, "fill", 1);
        C = color environment(envname, Rsp, "blur", blur);
    }
    return C;
}

#define ENVPARAMS envname, envspace, envrad, rayjitter, raysamples

#define DECLARE_ENVPARAMS \
    string envname, envspace; \
    uniform float envrad, rayjitter, raysamples

#define DECLARE_DEFAULTED_ENVPARAMS \
    string envname = "", envspace = "world"; \
    uniform float envrad = 100, rayjitter = 0, raysamples = 1

color SampleEnvironment(point P; vector R; float Kr, blur; DECLARE_ENVPARAMS;)
{
    color C = 0;
    float alpha;
    if (Kr > 0.0001) {
        if (envname == "raytrace")
            C = RayTrace(P, R, Kr, blur, rayjitter, raysamples, alpha);
        else if (envname != "" && envspace == "NDC")
            C = ReflMap(envname, P, blur, alpha);
        else if (envname != "")
            C = Environment(envname, envspace, envrad, P, R, blur, alpha);
    }
    return Kr * C;
}

#endif /* REFLECTIONS_H */
