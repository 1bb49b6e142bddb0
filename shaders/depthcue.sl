/* depthcue: an atmosphere that mixes the surface toward the background
 * colour linearly with depth() between mindistance and maxdistance (0 at
 * the near clipping plane, 1 at the far one) (RenderMan Interface
 * Specification, Appendix A). */
volume depthcue(float mindistance = 0; float maxdistance = 1; color background = 0;)
{
    float d = clamp((depth(P) - mindistance) / (maxdistance - mindistance), 0, 1);
    Ci = mix(Ci, background, d);
    Oi = mix(Oi, color(1, 1, 1), d);
}
