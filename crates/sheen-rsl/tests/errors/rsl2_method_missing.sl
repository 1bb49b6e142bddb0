class shiny(float Ks = 1)
{
    private color shade(normal n) { return Ks * color(n); }
    public void surface(output color Ci, Oi) {
        Ci = this->shde(N);
        Oi = 1;
    }
}
