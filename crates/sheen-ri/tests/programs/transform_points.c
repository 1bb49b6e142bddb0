/*
 * RiTransformPoints between the standard and named spaces of a small scene
 * whose matrices are easy to work out by hand (the test holds the values):
 * a 200x100 image, perspective with a 90-degree field of view, the camera
 * 5 units back, clipping planes at 1 and 100; inside the world Translate 1 2 3 (recorded as "mine",
 * where the surface shader is also given), then Rotate 90 about z and
 * Scale 2. Prints one line per call: its label and the points, or NULL.
 */
#include <ri.h>
#include <stdio.h>
#include <string.h>

static RtVoid say(RtInt code, RtInt severity, char *message) {
    size_t n = strcspn(message, "\n");
    printf("problem %d %d: %.*s\n", (int)code, (int)severity, (int)n, message);
}

static void show(const char *label, RtToken from, RtToken to, RtInt n, RtPoint *p) {
    RtPoint *out = RiTransformPoints(from, to, n, p);
    printf("%s:", label);
    if (out == NULL) {
        printf(" NULL\n");
        return;
    }
    for (RtInt i = 0; i < n; i++) printf(" %.6g %.6g %.6g", out[i][0], out[i][1], out[i][2]);
    printf("%s\n", out == p ? "" : " (not in place)");
}

int main(void) {
    RtFloat fov = 90.0f;
    RiErrorHandler(say);
    RiBegin(RI_NULL);
    RiFormat(200, 100, 1.0f);
    RiProjection(RI_PERSPECTIVE, RI_FOV, &fov, RI_NULL);
    RiClipping(1.0f, 100.0f);
    RiTranslate(0.0f, 0.0f, 5.0f);
    {
        /* Before RiWorldBegin: the CTM is world -> camera; no world yet. */
        RtPoint p[1] = {{0.0f, 0.0f, 1.0f}};
        show("before camera->raster", "camera", "raster", 1, p);
        RtPoint q[1] = {{0.0f, 0.0f, 0.0f}};
        show("before world->camera", "world", "camera", 1, q);
    }
    RiWorldBegin();
    RiTranslate(1.0f, 2.0f, 3.0f);
    RiCoordinateSystem("mine");
    RiSurface("matte", RI_NULL);
    RiRotate(90.0f, 0.0f, 0.0f, 1.0f);
    RiScale(2.0f, 2.0f, 2.0f);
    {
        RtPoint p[2] = {{1.0f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.0f}};
        show("object->world", "object", "world", 2, p);
        RtPoint c[1] = {{1.0f, 0.0f, 0.0f}};
        show("object->camera", "object", "camera", 1, c);
        RtPoint w[1] = {{0.0f, 0.0f, 0.0f}};
        show("world->current", "world", "current", 1, w);
        RtPoint m[1] = {{0.0f, 0.0f, 0.0f}};
        show("world->mine", "world", "mine", 1, m);
        RtPoint s[1] = {{0.0f, 0.0f, 0.0f}};
        show("shader->world", "shader", "world", 1, s);
        RtPoint sc[1] = {{1.0f, 0.0f, 0.0f}};
        show("object->screen", "object", "screen", 1, sc);
        RtPoint nd[1] = {{1.0f, 0.0f, 0.0f}};
        show("object->NDC", "object", "NDC", 1, nd);
        RtPoint r[1] = {{1.0f, 0.0f, 0.0f}};
        show("object->raster", "object", "raster", 1, r);
        show("raster->object", "raster", "object", 1, r);
        RtPoint u[1] = {{1.0f, 2.0f, 3.0f}};
        show("unknown", "object", "nowhere", 1, u);
        show("unchanged", "object", "object", 1, u);
        show("none", "world", "camera", 0, u);
    }
    RiWorldEnd();
    RiEnd();

    /* A context writing RIB has no scene to ask. */
    RiBegin("transform_points.rib");
    {
        RtPoint p[1] = {{1.0f, 2.0f, 3.0f}};
        show("writing", "object", "world", 1, p);
    }
    RiEnd();
    return 0;
}
