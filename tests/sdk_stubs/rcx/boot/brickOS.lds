/* Stand-in for the linker script that building the brickOS kernel writes (boot/brickOS.lds);
 * only its presence matters to Makefile.user's rules in the tests. */
