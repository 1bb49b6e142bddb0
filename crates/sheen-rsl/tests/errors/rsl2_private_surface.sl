class hidden(float Kd = 1)
{
    void surface(output color Ci, Oi) {
        Ci = Kd;
        Oi = 1;
    }
}
