/* shadowpoint: point light with inverse-square falloff whose light is
 * stopped where a shadow map says something lies between it and the
 * surface: shadowname, one map for every direction, or PRMan's six maps
 * rendered from the light along the world axes (sfpx looks along +x, sfnx
 * along -x, ...), each used for the points in its direction. samples,
 * width and blur go to shadow(); bias < 0 takes Attribute "shadow" "bias",
 * else Option "shadow" "bias" (or the range
 * "bias0" to "bias1"). "raytrace" as shadowname (or as one of the
 * six) traces the shadow instead: samples rays in a cone of half-angle
 * blur (radians; one ray when blur is 0), starting bias along the way when
 * bias >= 0, else the primitive's Attribute "trace" "bias". */
light shadowpoint(float intensity = 1; color lightcolor = 1;
                  point from = point "shader" (0, 0, 0);
                  string shadowname = "";
                  string sfpx = ""; string sfnx = ""; string sfpy = "";
                  string sfny = ""; string sfpz = ""; string sfnz = "";
                  float samples = 16; float width = 1; float blur = 0;
                  float bias = -1;)
{
    uniform float b = bias, b1 = -1;
    if (b < 0 && attribute("shadow:bias", b) == 0) {
        option("shadow:bias", b);
        option("shadow:bias1", b1); /* a range from b to b1 (PRMan 3, Aqsis) */
    }
    if (b1 < 0)
        b1 = b;
    uniform float rays = blur > 0 ? samples : 1;
#define SHADOWMAP(name) \
    if (name == "raytrace" || name == "shadow") { \
        if (bias >= 0) \
            shadowed = shadow(name, Ps, "samples", rays, "blur", blur, "bias", bias); \
        else \
            shadowed = shadow(name, Ps, "samples", rays, "blur", blur); \
    } else if (name != "") \
        shadowed = shadow(name, Ps, "samples", samples, "swidth", width, "twidth", width, \
                          "blur", blur, "bias", b, "bias1", b1)
    uniform float faces =
        (sfpx != "" || sfnx != "" || sfpy != "" || sfny != "" || sfpz != "" || sfnz != "") ? 1 : 0;
    illuminate(from) {
        Cl = intensity * lightcolor / (L . L);
        float shadowed = 0;
        if (shadowname != "") {
            SHADOWMAP(shadowname);
        } else if (faces != 0) {
            /* L runs from the light to the point: its largest world axis
             * names the map whose view holds the point. */
            vector Lw = vtransform("world", L);
            float ax = abs(xcomp(Lw)), ay = abs(ycomp(Lw)), az = abs(zcomp(Lw));
            if (ax >= ay && ax >= az) {
                if (xcomp(Lw) > 0) { SHADOWMAP(sfpx); } else { SHADOWMAP(sfnx); }
            } else if (ay >= az) {
                if (ycomp(Lw) > 0) { SHADOWMAP(sfpy); } else { SHADOWMAP(sfny); }
            } else {
                if (zcomp(Lw) > 0) { SHADOWMAP(sfpz); } else { SHADOWMAP(sfnz); }
            }
        }
        Cl *= 1 - shadowed;
    }
}
