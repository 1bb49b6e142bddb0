class wrong()
{
    public void surface(output color Ci) {
        Ci = 1;
    }
}
