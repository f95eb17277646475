# an imported fragment with a broken define: the error is located in this file
define ok = b &
