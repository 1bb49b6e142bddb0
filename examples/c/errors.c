/*
 * Mistakes a program can make, each reported through the error handler and
 * none of them fatal: the program's own handler prints one line per problem
 * (code, severity, the message's first line) on standard output, and the
 * program runs to its end.
 *
 *   errors
 */
#include <ri.h>
#include <stdio.h>
#include <string.h>

static int count = 0;

static RtVoid mine(RtInt code, RtInt severity, char *message) {
    char first[200];
    size_t n = strcspn(message, "\n");
    if (n >= sizeof first) n = sizeof first - 1;
    memcpy(first, message, n);
    first[n] = 0;
    count++;
    printf("problem %d: code %d severity %d: %s\n", count, (int)code, (int)severity, first);
}

int main(void) {
    RtFloat one = 1.0f;
    RiErrorHandler(mine);

    /* Out of order: no context yet. */
    RiSphere(1.0f, -1.0f, 1.0f, 360.0f, RI_NULL);

    RiBegin("errors_out.rib");
    /* An unknown token. */
    RiSurface("plastic", "shininess", &one, RI_NULL);
    /* A NULL where a value is required. */
    RiSphere(1.0f, -1.0f, 1.0f, 360.0f, "uniform float Kd", (RtPointer)0, RI_NULL);
    /* A NULL array of vertex counts. */
    RiPointsPolygons(2, (RtInt *)0, (RtInt *)0, RI_NULL);
    /* A bad inline declaration. */
    RiSphere(1.0f, -1.0f, 1.0f, 360.0f, "uniform flaot Kd", &one, RI_NULL);

    /* Ignored: nothing is said. */
    RiErrorHandler(RiErrorIgnore);
    RiSurface("plastic", "shininess", &one, RI_NULL);
    RiErrorHandler(mine);
    RiEnd();

    /* After the end: no context again. */
    RiWorldBegin();

    /* Rendering: the scene's own messages show the call as RIB. */
    RiBegin(RI_NULL);
    RiFormat(8, 8, 1.0f);
    RiDisplay("errors.tif", RI_FILE, RI_RGBA, RI_NULL);
    RiSphere(1.0f, -1.0f, 1.0f, 360.0f, RI_NULL);
    RiWorldBegin();
    RiSurface("nosuchshader", RI_NULL);
    RiAttributeEnd();
    RiWorldEnd();
    RiEnd();

    /* RiErrorPrint prints (on standard error); RiErrorAbort prints, then
     * ignores the rest of the context. */
    RiErrorHandler(RiErrorPrint);
    RiBegin("errors_abort.rib");
    RiSurface("plastic", "shininess", &one, RI_NULL);
    RiErrorHandler(RiErrorAbort);
    RiSurface("plastic", "glossiness", &one, RI_NULL);
    RiSphere(1.0f, -1.0f, 1.0f, 360.0f, RI_NULL);
    RiEnd();
    RiErrorHandler(mine);

    printf("survived with %d problems, last %d\n", count, (int)RiLastError);
    return 0;
}
