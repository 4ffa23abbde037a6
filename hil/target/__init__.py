"""The Cortex-M4 target under emulation: building the images and running them in QEMU
(:mod:`hil.target.qemu`), the kernel records run on the target and the host build and compared
bit for bit (:mod:`hil.target.kernels`, with the input vectors of :mod:`hil.target.vectors`),
the images' static figures: size, stack bound, symbols (:mod:`hil.target.elf`), the replay of
a recorded HIL run through the node core (:mod:`hil.target.replay`) and the target's figures
for ``make bench`` (:mod:`hil.target.bench`)."""
