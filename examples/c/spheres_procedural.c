/*
 * A compiled procedural, for Procedural "DynamicLoad" (RIB) or
 * RiProcedural(..., RiProcDynamicLoad, ...) (C): its parameter string is
 * groups of four numbers, "radius x y z", one sphere each.
 *
 *   Option "searchpath" "procedural" ["dir/with/the/plugin:&"]
 *   Procedural "DynamicLoad" ["spheres_procedural" "0.5 -0.6 0 0  0.3 0.6 0.2 0"]
 *              [-1.1 0.9 -0.5 0.5 -0.5 0.5]
 *
 * Subdivide hands each sphere back to the renderer as a procedural of its
 * own, with its own bound, so the renderer subdivides only the spheres it
 * can see; each of those adds its sphere with plain Ri calls. Only ri.h is
 * used: the Ri procedures come from the program that loads the plug-in.
 *
 * Build (see the README):
 *   cc -shared -fPIC spheres_procedural.c -I crates/sheen-ri/include -o spheres_procedural.so
 */
#include <stdlib.h>
#include <string.h>
#include <ri.h>

typedef struct {
    int count;
    RtFloat *spheres; /* radius x y z, count times */
} Spheres;

/* The parameter string as numbers; a trailing group of fewer than four is
 * ignored. */
RtPointer ConvertParameters(RtString paramstr) {
    Spheres *s = malloc(sizeof *s);
    char *p = paramstr;
    if (!s) return NULL;
    s->count = 0;
    s->spheres = NULL;
    for (;;) {
        RtFloat v[4];
        RtFloat *grown;
        int i;
        for (i = 0; i < 4; i++) {
            char *end;
            v[i] = (RtFloat)strtod(p, &end);
            if (end == p) break;
            p = end;
        }
        if (i < 4) break;
        grown = realloc(s->spheres, (size_t)(s->count + 1) * sizeof v);
        if (!grown) break;
        s->spheres = grown;
        memcpy(s->spheres + 4 * s->count, v, sizeof v);
        s->count++;
    }
    return s;
}

/* One sphere, its centre and radius as data. */
static RtVoid subdivide_sphere(RtPointer data, RtFloat detail) {
    RtFloat *v = data;
    (void)detail;
    RiTransformBegin();
    RiTranslate(v[1], v[2], v[3]);
    RiSphere(v[0], -v[0], v[0], 360.0f, RI_NULL);
    RiTransformEnd();
}

RtVoid Subdivide(RtPointer data, RtFloat detail) {
    Spheres *s = data;
    int i;
    (void)detail;
    if (!s) return;
    for (i = 0; i < s->count; i++) {
        RtFloat *v = malloc(4 * sizeof(RtFloat));
        RtBound bound;
        if (!v) return;
        memcpy(v, s->spheres + 4 * i, 4 * sizeof(RtFloat));
        bound[0] = v[1] - v[0];
        bound[1] = v[1] + v[0];
        bound[2] = v[2] - v[0];
        bound[3] = v[2] + v[0];
        bound[4] = v[3] - v[0];
        bound[5] = v[3] + v[0];
        RiProcedural(v, bound, subdivide_sphere, RiProcFree);
    }
}

RtVoid Free(RtPointer data) {
    Spheres *s = data;
    if (!s) return;
    free(s->spheres);
    free(s);
}
