/*
 * The spheres of spheres_procedural.c, loaded by a program: the same
 * plastic-sphere lighting as sphere.c, and one RiProcedural that names the
 * compiled plug-in (RiProcDynamicLoad), found along the procedural search
 * path.
 *
 *   dynamic_load PLUGIN_DIR [IMAGE]
 *
 * The plug-in's own Ri calls are resolved against this program's RI
 * library, so link it with the shared library (-lsheen_ri); a program
 * linked with libsheen_ri.a must export its symbols (-rdynamic) for a
 * plug-in to find them.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <ri.h>

int main(int argc, char **argv) {
    RtString path, *data;
    RtBound bound = {-1.1f, 5.3f, -0.5f, 5.3f, -0.5f, 0.5f};
    RtFloat ambient = 0.2f;
    RtPoint from = {-1.0f, 1.0f, -1.0f}, to = {0.0f, 0.0f, 0.0f};
    RtColor orange = {1.0f, 0.5f, 0.2f};
    if (argc < 2) {
        fprintf(stderr, "usage: dynamic_load PLUGIN_DIR [IMAGE]\n");
        return 2;
    }
    path = malloc(strlen(argv[1]) + 3);
    sprintf(path, "%s:&", argv[1]);

    RiBegin(RI_NULL);
    RiFormat(64, 48, 1.0f);
    RiPixelSamples(2, 2);
    RiDisplay(argc > 2 ? argv[2] : "dynamic_load.tif", RI_FILE, RI_RGBA, RI_NULL);
    RiProjection(RI_ORTHOGRAPHIC, RI_NULL);
    RiScreenWindow(-1.5f, 1.5f, -1.125f, 1.125f);
    RiOption("searchpath", "string procedural", &path, RI_NULL);
    RiWorldBegin();
    RiLightSource(RI_AMBIENTLIGHT, RI_INTENSITY, &ambient, RI_NULL);
    RiLightSource(RI_DISTANTLIGHT, RI_FROM, from, RI_TO, to, RI_NULL);
    RiSurface(RI_PLASTIC, RI_NULL);
    RiTranslate(0.0f, 0.0f, 2.0f);
    RiColor(orange);
    /* The plug-in's name and its parameter string; freed by RiProcFree. */
    data = malloc(2 * sizeof(RtString));
    data[0] = "spheres_procedural";
    data[1] = "0.5 -0.6 0 0  0.3 0.6 0.2 0  0.3 5 5 0";
    RiProcedural(data, bound, RiProcDynamicLoad, RiProcFree);
    RiWorldEnd();
    RiEnd();
    free(path);
    return 0;
}
