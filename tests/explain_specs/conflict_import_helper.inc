# imported by conflict_import.ltl
guarantee always eventually x = 3
