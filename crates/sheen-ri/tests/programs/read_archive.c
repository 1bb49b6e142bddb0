/*
 * RiReadArchive with a callback: the program writes an archive with
 * comments and structure comments (and one it reads in turn), reads it,
 * and prints each record the callback is given, then asks for a
 * deformation shader (which Sheen does not have) and prints that
 * message whole, its lines joined by " | ".
 */
#include <ri.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

static RtVoid record(RtToken type, char *format, ...) {
    char text[256];
    va_list args;
    va_start(args, format);
    vsnprintf(text, sizeof text, format, args);
    va_end(args);
    printf("%s [%s]\n", type, text);
}

static RtVoid say(RtInt code, RtInt severity, char *message) {
    printf("problem %d %d: ", (int)code, (int)severity);
    for (; *message; message++) {
        if (*message == '\n') printf(" | ");
        else putchar(*message);
    }
    printf("\n");
}

int main(void) {
    FILE *f = fopen("lamp.rib", "w");
    if (!f) return 1;
    fputs("##RenderMan RIB-Structure 1.1\n# the lamp\nAttributeBegin # a trailing one\n"
          "ReadArchive \"shade.rib\"\nSphere 1 -1 1 360\nAttributeEnd\n##EndOfLamp\n", f);
    fclose(f);
    f = fopen("shade.rib", "w");
    if (!f) return 1;
    fputs("#the shade\nColor [1 0 0]\n", f);
    fclose(f);

    RiErrorHandler(say);
    RiBegin(RI_NULL);
    RiFormat(8, 8, 1.0f);
    RiDisplay("read_archive.tif", RI_FILE, RI_RGBA, RI_NULL);
    RiWorldBegin();
    RiReadArchive("lamp.rib", record, RI_NULL);
    printf("without a callback\n");
    RiReadArchive("lamp.rib", NULL, RI_NULL);
    RiDeformation("twist", RI_NULL);
    RiDeformation("twist", RI_NULL);
    RiWorldEnd();
    RiEnd();
    return 0;
}
