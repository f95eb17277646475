# imported by mixer.ltl: the valves may never be open together
guarantee always !(hot & cold)  # core
