namespace vismap {}
