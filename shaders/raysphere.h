/*
 * raysphere.h — where a ray meets a sphere centred on the origin:
 *
 *   float raysphere(point E; vector I; float r; float eps;
 *                   output float t0, t1)
 *
 * E is the ray's origin and I its unit direction; r the sphere's radius.
 * Returns how many intersections lie farther than eps along the ray (0, 1
 * or 2) and their distances, t0 the nearer (when only one is ahead, t0 is
 * it and t1 the one behind). Built into Sheen; no include directory is
 * needed.
 */

#ifndef RAYSPHERE_H
#define RAYSPHERE_H 1

float raysphere(point E; vector I; float r; float eps; output float t0, t1;)
{
    /* |E + t I|^2 = r^2 with |I| = 1: t^2 + 2 (E.I) t + E.E - r^2 = 0 */
    float b = 2 * (vector(E) . I);
    float c = (vector(E) . vector(E)) - r * r;
    float disc = b * b - 4 * c;
    float hits = 0;
    t0 = 0;
    t1 = 0;
    if (disc > 0) {
        float sd = sqrt(disc);
        t0 = (-b - sd) / 2;
        t1 = (-b + sd) / 2;
        if (t1 > eps) {
            if (t0 > eps) {
                hits = 2;
            } else {
                float tmp = t0;
                t0 = t1;
                t1 = tmp;
                hits = 1;
            }
        }
    }
    return hits;
}

#endif /* RAYSPHERE_H */
