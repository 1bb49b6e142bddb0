/*
 * A sphere under a light, filtered by the filter named on the command
 * line: "mine" (a box filter written here), "box" (RiBoxFilter) or
 * "gaussian" (RiGaussianFilter), 2 pixels wide.
 *
 *   own_filter mine|box|gaussian image.tif
 */
#include <ri.h>
#include <string.h>

static RtFloat my_box(RtFloat x, RtFloat y, RtFloat xwidth, RtFloat ywidth) {
    (void)x; (void)y; (void)xwidth; (void)ywidth;
    return 1.0f;
}

int main(int argc, char **argv) {
    RtFilterFunc filter = my_box;
    if (argc < 3) return 2;
    if (strcmp(argv[1], "box") == 0) filter = RiBoxFilter;
    if (strcmp(argv[1], "gaussian") == 0) filter = RiGaussianFilter;
    RiBegin(RI_NULL);
    RiFormat(48, 48, 1.0f);
    RiDisplay(argv[2], RI_FILE, RI_RGBA, RI_NULL);
    RiPixelSamples(3.0f, 3.0f);
    RiPixelFilter(filter, 2.0f, 2.0f);
    RiProjection(RI_ORTHOGRAPHIC, RI_NULL);
    RiScreenWindow(-1.25f, 1.25f, -1.25f, 1.25f);
    RiTranslate(0.0f, 0.0f, 5.0f);
    RiWorldBegin();
    RiLightSource(RI_DISTANTLIGHT, RI_NULL);
    RiSurface("matte", RI_NULL);
    RiSphere(1.0f, -1.0f, 1.0f, 360.0f, RI_NULL);
    RiWorldEnd();
    RiEnd();
    return 0;
}
