/* target.ld - memory map of the instruction-count harness: code and constants in "flash"
   at 0x08000000 (as on an STM32F4), data, bss and stack in RAM at 0x20000000; the host loads
   every segment where it runs (no copy at start-up), and maps the table at 0x60000000. */
ENTRY(flock_target_entry)
MEMORY
{
    FLASH (rx) : ORIGIN = 0x08000000, LENGTH = 1M
    RAM (rwx)  : ORIGIN = 0x20000000, LENGTH = 128K
}
SECTIONS
{
    .text : { KEEP(*(.text.flock_target_entry)) *(.text*) *(.rodata*) } > FLASH
    .ARM.exidx : { *(.ARM.exidx*) } > FLASH
    .data : { *(.data*) } > RAM
    .bss (NOLOAD) : { *(.bss*) *(COMMON) } > RAM
    /DISCARD/ : { *(.ARM.attributes) *(.comment) }
}
