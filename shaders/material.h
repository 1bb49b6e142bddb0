/*
 * material.h — whole materials as functions, with the names and
 * signatures of the Advanced RenderMan tradition. Each returns the
 * reflected colour (set Ci to it, times Os); Nf is the unit normal facing
 * the viewer, basecolor the surface colour (usually Cs).
 *
 *   MaterialMatte(Nf, basecolor, Ka, Kd)                 Lambert
 *   MaterialPlastic(Nf, basecolor, Ka, Kd, Ks, roughness)
 *                                      the standard plastic: white highlight
 *   MaterialRoughMetal(Nf, basecolor, Ka, Kd, Ks, roughness)
 *                                      highlight tinted by basecolor
 *   MaterialThinPlastic(Nf, V, basecolor, Ka, Kd, Kt, Ks, roughness)
 *                                      plastic lit from behind as well (Kt)
 *   MaterialClay(Nf, basecolor, Ka, Kd, roughness)      Oren-Nayar diffuse
 *   MaterialCeramic(Nf, basecolor, Ka, Kd, Ks, roughness, specsharpness)
 *                                      plastic with a glossy (flat) highlight
 *   MaterialBrushedMetal(Nf, basecolor, Ka, Kd, Ks, xdir, uroughness,
 *                        vroughness)   Ward anisotropic metal
 *   MaterialShinyMetal(Nf, basecolor, Ka, Kd, Ks, roughness, Kr, blur,
 *                      twosided, ENVPARAMS...)     metal reflecting its
 *                                      surroundings (reflections.h)
 *   MaterialShinyPlastic(Nf, basecolor, Ka, Kd, Ks, roughness, Kr, blur,
 *                        ior, twosided, ENVPARAMS...)   plastic with
 *                                      Fresnel-weighted reflections
 *   MaterialGlass(Nf, basecolor, Ka, Kd, Ks, roughness, Kr, reflblur, Kt,
 *                 refrblur, eta, transmitcolor, refrrayjitter,
 *                 refrraysamples, ENVPARAMS...)    reflection and
 *                                      refraction by Fresnel, refraction
 *                                      traced
 *
 * twosided = 0 gives no reflection where the normal faces away from the
 * viewer before faceforward. Built into Sheen; no include directory is
 * needed.
 */

#ifndef MATERIAL_H
#define MATERIAL_H 1

#include "locillum.h"
#include "reflections.h"

color MaterialMatte(normal Nf; color basecolor; float Ka, Kd;)
{
    return basecolor * (Ka * ambient() + Kd * diffuse(Nf));
}

color MaterialPlastic(normal Nf; color basecolor; float Ka, Kd, Ks, roughness;)
{
    extern vector I;
    return basecolor * (Ka * ambient() + Kd * diffuse(Nf))
         + Ks * specular(Nf, -normalize(I), roughness);
}

color MaterialRoughMetal(normal Nf; color basecolor; float Ka, Kd, Ks, roughness;)
{
    extern vector I;
    return basecolor * (Ka * ambient() + Kd * diffuse(Nf)
                        + Ks * specular(Nf, -normalize(I), roughness));
}

color MaterialThinPlastic(normal Nf; vector V; color basecolor; float Ka, Kd, Kt, Ks, roughness;)
{
    return basecolor * (Ka * ambient() + Kd * diffuse(Nf) + Kt * diffuse(-Nf))
         + Ks * specular(Nf, V, roughness);
}

color MaterialClay(normal Nf; color basecolor; float Ka, Kd, roughness;)
{
    extern vector I;
    return basecolor * (Ka * ambient() + Kd * LocIllumOrenNayar(Nf, -normalize(I), roughness));
}

color MaterialCeramic(normal Nf; color basecolor; float Ka, Kd, Ks, roughness, specsharpness;)
{
    extern vector I;
    return basecolor * (Ka * ambient() + Kd * diffuse(Nf))
         + Ks * LocIllumGlossy(Nf, -normalize(I), roughness, specsharpness);
}

color MaterialBrushedMetal(normal Nf; color basecolor; float Ka, Kd, Ks; vector xdir;
                           float uroughness, vroughness;)
{
    extern vector I;
    return basecolor * (Ka * ambient() + Kd * diffuse(Nf)
                        + Ks * LocIllumWardAnisotropic(Nf, -normalize(I), xdir, uroughness, vroughness));
}

color MaterialShinyMetal(normal Nf; color basecolor; float Ka, Kd, Ks, roughness, Kr, blur;
                         uniform float twosided; DECLARE_ENVPARAMS;)
{
    extern point P;
    extern vector I;
    extern normal N;
    vector IN = normalize(I);
    color env = 0;
    if (twosided > 0 || (N . I) <= 0)
        env = SampleEnvironment(P, reflect(IN, Nf), Kr, blur, ENVPARAMS);
    return basecolor * (Ka * ambient() + Kd * diffuse(Nf)
                        + Ks * specular(Nf, -IN, roughness) + env);
}

color MaterialShinyPlastic(normal Nf; color basecolor; float Ka, Kd, Ks, roughness, Kr, blur, ior;
                           uniform float twosided; DECLARE_ENVPARAMS;)
{
    extern point P;
    extern vector I;
    extern normal N;
    vector IN = normalize(I);
    float fkr, fkt;
    fresnel(IN, Nf, 1 / ior, fkr, fkt);
    color env = 0;
    if (twosided > 0 || (N . I) <= 0)
        env = SampleEnvironment(P, reflect(IN, Nf), fkr * Kr, blur, ENVPARAMS);
    return basecolor * (Ka * ambient() + Kd * diffuse(Nf))
         + Ks * specular(Nf, -IN, roughness) + env;
}

color MaterialGlass(normal Nf; color basecolor; float Ka, Kd, Ks, roughness, Kr, reflblur;
                    float Kt, refrblur, eta; color transmitcolor;
                    uniform float refrrayjitter, refrraysamples; DECLARE_ENVPARAMS;)
{
    extern point P;
    extern vector I;
    extern normal N;
    vector IN = normalize(I);
    /* Entering when the true normal faces the viewer, leaving otherwise. */
    float e = (N . I) <= 0 ? 1 / eta : eta;
    float fkr, fkt;
    vector R, T;
    fresnel(IN, Nf, e, fkr, fkt, R, T);
    fkt = 1 - fkr;
    color C = basecolor * (Ka * ambient() + Kd * diffuse(Nf))
            + Ks * specular(Nf, -IN, roughness)
            + SampleEnvironment(P, R, fkr * Kr, reflblur, ENVPARAMS);
    if (fkt * Kt > 0.0001 && length(T) > 0) {
        float alpha;
        C += fkt * Kt * transmitcolor
           * RayTrace(P, T, 1, refrblur, refrrayjitter, refrraysamples, alpha);
    }
    return C;
}

#endif /* MATERIAL_H */
