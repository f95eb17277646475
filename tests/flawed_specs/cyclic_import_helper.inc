import "cyclic_import.ltl"
env h : bool
