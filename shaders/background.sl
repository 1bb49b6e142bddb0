/* The standard background imager (rsl.md §14): lays the image over a
 * background of colour `background` and coverage `bgalpha`, so by default
 * fills what the image does not cover and leaves every pixel opaque.
 * PRMan's built-in background takes "color color" and "float alpha"
 * (RenderMan for Maya writes both); RSL cannot call a parameter `color`,
 * so Sheen binds those two to `background` and `bgalpha`. */
imager background(color background = 1; float bgalpha = 1)
{
    Ci += (1 - alpha) * bgalpha * background;
    alpha += (1 - alpha) * bgalpha;
    Oi = alpha;
}
