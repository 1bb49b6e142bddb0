/*
 * A plastic sphere under an ambient and a distant light, seen through an
 * orthographic camera: a RenderMan Interface 3.2 program that knows nothing
 * of the renderer but ri.h.
 *
 *   sphere [IMAGE [RIB]]
 *
 * renders IMAGE (default sphere.tif); with RIB, writes the scene to that
 * RIB file instead of rendering it (sphere.rib beside this file is the same
 * scene written by hand).
 *
 * Build (see the README):
 *   cc sphere.c -I crates/sheen-ri/include -L target/release -lsheen_ri -Wl,-rpath,target/release -o sphere
 */
#include <ri.h>

int main(int argc, char **argv) {
    char *image = argc > 1 ? argv[1] : "sphere.tif";
    RtToken rib = argc > 2 ? argv[2] : RI_NULL;
    RtFloat ambient = 0.2f, intensity = 1.0f;
    RtPoint from = {-1.0f, 1.0f, -1.0f}, to = {0.0f, 0.0f, 0.0f};
    RtColor orange = {1.0f, 0.5f, 0.2f};
    RtFloat kd = 0.6f, ks = 0.5f, roughness = 0.15f;

    RiBegin(rib);
    RiFormat(96, 96, 1.0f);
    RiPixelSamples(2, 2);
    RiDisplay(image, RI_FILE, RI_RGBA, RI_NULL);
    RiProjection(RI_ORTHOGRAPHIC, RI_NULL);
    RiScreenWindow(-1.25f, 1.25f, -1.25f, 1.25f);
    RiTranslate(0.0f, 0.0f, 5.0f);
    RiWorldBegin();
    RiLightSource(RI_AMBIENTLIGHT, RI_INTENSITY, &ambient, RI_NULL);
    RiLightSource(RI_DISTANTLIGHT, RI_INTENSITY, &intensity, RI_FROM, from, RI_TO, to, RI_NULL);
    RiAttributeBegin();
    RiColor(orange);
    RiSurface(RI_PLASTIC, RI_KD, &kd, RI_KS, &ks, RI_ROUGHNESS, &roughness, RI_NULL);
    RiSphere(1.0f, -1.0f, 1.0f, 360.0f, RI_NULL);
    RiAttributeEnd();
    RiWorldEnd();
    RiEnd();
    return 0;
}
