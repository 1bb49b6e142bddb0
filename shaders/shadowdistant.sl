/* shadowdistant: distant light whose light is stopped where the shadow map
 * says something lies between it and the surface. samples, width and blur
 * go to shadow(); bias < 0 takes Attribute "shadow" "bias",
 * else Option "shadow" "bias" (or the range
 * "bias0" to "bias1"). shadowname "raytrace" traces the shadow
 * instead: samples rays in a cone of half-angle blur (radians; one ray
 * when blur is 0), starting bias along the way when bias >= 0, else the
 * primitive's Attribute "trace" "bias". */
light shadowdistant(float intensity = 1; color lightcolor = 1;
                    point from = point "shader" (0, 0, 0);
                    point to = point "shader" (0, 0, 1);
                    string shadowname = ""; float samples = 16; float width = 1; float blur = 0;
                    float bias = -1;)
{
    uniform float b = bias, b1 = -1;
    if (b < 0 && attribute("shadow:bias", b) == 0) {
        option("shadow:bias", b);
        option("shadow:bias1", b1); /* a range from b to b1 (PRMan 3, Aqsis) */
    }
    if (b1 < 0)
        b1 = b;
    uniform float traced = (shadowname == "raytrace" || shadowname == "shadow") ? 1 : 0;
    uniform float rays = blur > 0 ? samples : 1;
    solar(to - from, 0) {
        Cl = intensity * lightcolor;
        if (traced != 0) {
            if (bias >= 0)
                Cl *= 1 - shadow(shadowname, Ps, "samples", rays, "blur", blur, "bias", bias);
            else
                Cl *= 1 - shadow(shadowname, Ps, "samples", rays, "blur", blur);
        } else if (shadowname != "")
            Cl *= 1 - shadow(shadowname, Ps, "samples", samples, "swidth", width, "twidth", width,
                             "blur", blur, "bias", b, "bias1", b1);
    }
}
