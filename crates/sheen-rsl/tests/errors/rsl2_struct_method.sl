struct Counter {
    float n = 0;
};

surface counts()
{
    Counter c;
    c->add(1);
    Ci = c->n;
}
