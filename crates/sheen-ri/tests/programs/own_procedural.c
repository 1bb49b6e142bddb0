/*
 * A program's own RiProcedural: one whose bound the camera sees (a sphere
 * of radius 0.5 in a 64x64 orthographic view of -1..1) and one far off the
 * image. Prints each call of the subdivide and free functions, with the
 * detail given and, from inside the subdivision, where the procedural's
 * origin lands in raster space; then asks for a DynamicLoad plug-in that
 * does not exist, and prints the first line of each message.
 *
 *   own_procedural image.tif
 */
#include <ri.h>
#include <stdio.h>

static RtVoid subdivide(RtPointer data, RtFloat detail) {
    RtPoint origin[1] = {{0.0f, 0.0f, 0.0f}};
    printf("subdivide %s detail %g\n", (const char *)data, detail);
    if (RiTransformPoints("object", "raster", 1, origin))
        printf("origin in raster %g %g\n", origin[0][0], origin[0][1]);
    RiSphere(0.5f, -0.5f, 0.5f, 360.0f, RI_NULL);
}

static RtVoid say(RtInt code, RtInt severity, char *message) {
    size_t n = 0;
    while (message[n] && message[n] != '\n') n++;
    printf("problem %d %d: %.*s\n", (int)code, (int)severity, (int)n, message);
}

static RtVoid release(RtPointer data) {
    printf("free %s\n", (const char *)data);
}

int main(int argc, char **argv) {
    RtBound seen = {-0.5f, 0.5f, -0.5f, 0.5f, -0.5f, 0.5f};
    RtBound unseen = {10.0f, 11.0f, -0.5f, 0.5f, -0.5f, 0.5f};
    RtString missing[2] = {"nosuch", ""};
    RiErrorHandler(say);
    RiBegin(RI_NULL);
    RiFormat(64, 64, 1.0f);
    RiDisplay(argc > 1 ? argv[1] : "own_procedural.tif", RI_FILE, RI_RGBA, RI_NULL);
    RiProjection(RI_ORTHOGRAPHIC, RI_NULL);
    RiScreenWindow(-1.0f, 1.0f, -1.0f, 1.0f);
    RiTranslate(0.0f, 0.0f, 5.0f);
    RiWorldBegin();
    RiSurface("constant", RI_NULL);
    RiProcedural((RtPointer) "unseen", unseen, subdivide, release);
    printf("unseen made\n");
    RiProcedural((RtPointer) "seen", seen, subdivide, release);
    printf("seen made\n");
    /* A plug-in that is not there: one message, the render goes on. */
    RiProcedural((RtPointer)missing, seen, RiProcDynamicLoad, NULL);
    RiWorldEnd();
    RiEnd();
    return 0;
}
