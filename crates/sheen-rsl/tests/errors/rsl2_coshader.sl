surface wrong()
{
    varying shader a = null;
    shader b[2];
    float x = 1;
    x->method();
    shader c = getshader(1);
    float n = getvar(c, "Kd", 2);
    shader d = 3;
    shader e = getshader("base");
    color ok = e->getColor(P);
    Ci = x + n + ok;
}
