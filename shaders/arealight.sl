/* arealight: the light of an AreaLightSource's surface (the usual shader of
   BMRT and Pixie). It runs once per sample point on the light's geometry,
   with P and N that point and its normal: each point lights the side its
   normal faces, by the cosine there over the square of the distance. The
   renderer averages the samples, so the light's brightness does not grow
   with its area. */
light arealight(float intensity = 1; color lightcolor = 1;)
{
    normal Nl = normalize(N);
    illuminate(P, Nl, PI / 2)
        Cl = intensity * lightcolor * (normalize(L) . Nl) / (L . L);
}
