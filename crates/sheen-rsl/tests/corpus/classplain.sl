class myshader(float Kd = 1)
{
    public void surface(output color Ci, Oi)
    {
        Ci = Kd * Cs;
    }
}
