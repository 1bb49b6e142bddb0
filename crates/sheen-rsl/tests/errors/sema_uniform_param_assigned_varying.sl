surface banded(uniform float level = 0)
{
    level = s;
    Ci = level;
}
