/* fog: an atmosphere that mixes the surface toward the background colour
 * with the distance light travels to the eye, 1 - exp(-length(I)/distance)
 * (RenderMan Interface Specification, Appendix A). */
volume fog(float distance = 1; color background = 0;)
{
    float d = 1 - exp(-length(I) / distance);
    Ci = mix(Ci, background, d);
    Oi = mix(Oi, color(1, 1, 1), d);
}
