surface usescoshader()
{
    shader s = getshader("base");
    Ci = s->getColor(P);
    Oi = 1;
}
