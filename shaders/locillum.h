/*
 * locillum.h — local illumination models beyond diffuse() and
 * specular(), with the names and signatures of the Advanced RenderMan
 * tradition. N is the unit normal facing the viewer, V the unit vector
 * toward the viewer (-normalize(I)); each sums over the lights.
 *
 *   LocIllumOrenNayar(N, V, roughness)
 *       Oren and Nayar's rough diffuse surface; roughness is the standard
 *       deviation (radians) of the facet slopes, 0 being Lambert
 *   LocIllumWardAnisotropic(N, V, xdir, xroughness, yroughness)
 *       Ward's anisotropic highlight; xdir the direction (in the surface)
 *       of the xroughness slope deviation
 *   LocIllumGlossy(N, V, roughness, sharpness)
 *       a highlight with a flat top and an edge whose crispness is
 *       sharpness (0 soft, 1 a hard edge), size set by roughness
 *
 * Lights with __nondiffuse (Oren-Nayar) or __nonspecular (the two
 * highlights) set to 1 are left out. Built into Sheen; no include
 * directory is needed.
 */

#ifndef LOCILLUM_H
#define LOCILLUM_H 1

color LocIllumOrenNayar(normal N; vector V; float roughness;)
{
    extern point P;
    float sigma2 = roughness * roughness;
    float A = 1 - 0.5 * sigma2 / (sigma2 + 0.33);
    float B = 0.45 * sigma2 / (sigma2 + 0.09);
    float cos_r = V . N;
    float theta_r = acos(clamp(cos_r, -1, 1));
    vector V_perp = normalize(V - N * cos_r);
    color C = 0;
    illuminance (P, N, PI / 2) {
        float nondiff = 0;
        lightsource("__nondiffuse", nondiff);
        if (nondiff < 1) {
            vector LN = normalize(L);
            float cos_i = LN . N;
            float theta_i = acos(clamp(cos_i, -1, 1));
            float cos_phi = V_perp . normalize(LN - N * cos_i);
            float alpha = max(theta_i, theta_r);
            float beta = min(theta_i, theta_r);
            C += (1 - nondiff) * Cl * cos_i
               * (A + B * max(0, cos_phi) * sin(alpha) * tan(beta));
        }
    }
    return C;
}

color LocIllumWardAnisotropic(normal N; vector V; vector xdir; float xroughness, yroughness;)
{
    extern point P;
    float cos_r = V . N;
    color C = 0;
    if (cos_r > 0) {
        vector X = normalize(xdir - N * (xdir . N));
        vector Y = N ^ X;
        float ax = max(xroughness, 1e-4), ay = max(yroughness, 1e-4);
        illuminance (P, N, PI / 2) {
            float nonspec = 0;
            lightsource("__nonspecular", nonspec);
            if (nonspec < 1) {
                vector LN = normalize(L);
                float cos_i = LN . N;
                if (cos_i > 0) {
                    vector H = normalize(V + LN);
                    float hn = H . N;
                    float hx = (H . X) / ax, hy = (H . Y) / ay;
                    float e = -2 * (hx * hx + hy * hy) / (1 + hn);
                    C += (1 - nonspec) * Cl * cos_i * exp(e)
                       / (4 * PI * ax * ay * sqrt(cos_i * cos_r));
                }
            }
        }
    }
    return C;
}

color LocIllumGlossy(normal N; vector V; float roughness, sharpness;)
{
    extern point P;
    float w = 0.18 * (1 - sharpness);
    color C = 0;
    illuminance (P, N, PI / 2) {
        float nonspec = 0;
        lightsource("__nonspecular", nonspec);
        if (nonspec < 1) {
            vector H = normalize(normalize(L) + V);
            C += (1 - nonspec) * Cl
               * smoothstep(0.72 - w, 0.72 + w, pow(max(0, N . H), 1 / max(roughness, 1e-4)));
        }
    }
    return C;
}

#endif /* LOCILLUM_H */
