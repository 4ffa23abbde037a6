/* ringclimb Cortex-M4 port — linker script for QEMU's mps2-an386 (Cortex-M4, AN386 FPGA image).
 *
 * Memory map (QEMU hw/arm/mps2.c, AN385/AN386; checked by experiment, see README.md):
 *   0x00000000 .. 0x003fffff  ZBT SSRAM1, 4 MiB: stands in for flash (vector table at 0)
 *   0x20000000 .. 0x203fffff  ZBT SSRAM2&3, 4 MiB: RAM
 *   0x1fxxxxxx                unmapped: an access faults
 *
 * RAM layout, from 0x20000000 up:  [ stack | .data | .bss ]
 * The stack sits at the bottom of RAM and grows down toward 0x1fffffff, which is unmapped: an
 * overflow faults at once instead of silently overwriting .data/.bss.  The reset handler paints
 * the whole stack region with RC_CM4_STACK_PAINT (startup.S) so the high-water mark can be read
 * back after a run (rc_cm4_stack_used).
 *
 * Symbols that a link may set with --defsym:
 *   __stack_size    bytes reserved for the one (main) stack, default 2048 (the node budget)
 *   __flash_budget  link fails when vectors + code + rodata + .data image exceed it (default: all)
 *   __ram_budget    link fails when static RAM (.data + .bss, stack excluded) exceeds it
 */
MEMORY
{
    FLASH (rx)  : ORIGIN = 0x00000000, LENGTH = 4M
    RAM   (rwx) : ORIGIN = 0x20000000, LENGTH = 4M
}

__stack_size   = DEFINED(__stack_size)   ? __stack_size   : 2048;
__flash_budget = DEFINED(__flash_budget) ? __flash_budget : LENGTH(FLASH);
__ram_budget   = DEFINED(__ram_budget)   ? __ram_budget   : LENGTH(RAM);

ENTRY(rc_cm4_reset)

SECTIONS
{
    .vectors ORIGIN(FLASH) :
    {
        KEEP(*(.vectors))
    } > FLASH

    .text :
    {
        *(.text .text.*)
        *(.rodata .rodata.*)
        . = ALIGN(4);
    } > FLASH

    /* No C++ and no unwinding: libgcc's helpers carry unwind tables we never use. */
    /DISCARD/ :
    {
        *(.ARM.exidx .ARM.exidx.* .ARM.extab .ARM.extab.* .gnu.linkonce.armexidx.*)
    }

    .stack (NOLOAD) : ALIGN(8)
    {
        __stack_bottom = .;
        . += __stack_size;
        . = ALIGN(8);
        __stack_top = .;
    } > RAM

    .data : ALIGN(4)
    {
        __data_start = .;
        *(.data .data.*)
        . = ALIGN(4);
        __data_end = .;
    } > RAM AT > FLASH
    __data_load = LOADADDR(.data);

    .bss (NOLOAD) : ALIGN(4)
    {
        __bss_start = .;
        *(.bss .bss.* COMMON)
        . = ALIGN(4);
        __bss_end = .;
    } > RAM

    __flash_used = __data_load + (__data_end - __data_start) - ORIGIN(FLASH);
    __ram_used = (__data_end - __data_start) + (__bss_end - __bss_start);

    ASSERT(__flash_used <= __flash_budget, "ringclimb: flash budget exceeded")
    ASSERT(__ram_used <= __ram_budget, "ringclimb: static RAM budget exceeded")
    ASSERT(__stack_size % 8 == 0, "ringclimb: stack size must be a multiple of 8")

    /* keep the debug sections; everything else unknown is an error to notice */
    .comment 0 : { *(.comment) }
    .ARM.attributes 0 : { KEEP(*(.ARM.attributes)) }
}
