/* Memory layout of QEMU's `mps2-an500` machine (ARM MPS2 + AN500 FPGA image,
 * Cortex-M7), as modelled by QEMU's hw/arm/mps2.c (same layout as AN385/AN386)
 * and confirmed with `info mtree` on QEMU 10.0.2:
 *
 *   0x00000000 .. 0x003fffff  ZBT SSRAM1, 4 MiB   (mirrored at 0x00400000)
 *   0x20000000 .. 0x203fffff  ZBT SSRAM2&3, 4 MiB (mirrored at 0x20400000)
 *   0x60000000 .. 0x60ffffff  PSRAM, 16 MiB       (AN500 only; unused here)
 *
 * In QEMU all of these are plain RAM. SSRAM1 at address 0 holds the vector
 * table and code: `-kernel` loads the ELF's segments there and the core boots
 * from the vector table at 0 (VTOR reset value). We call it FLASH because that
 * is the region name cortex-m-rt's link.x expects.
 */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}

/* The stack starts at the top of RAM (the cortex-m-rt default:
 * _stack_start = ORIGIN(RAM) + LENGTH(RAM)) and may grow down to
 * _stack_end = end of .bss/.uninit. With the `paint-stack` feature,
 * cortex-m-rt's Reset handler fills [_stack_end, _stack_start) with
 * 0xCCCCCCCC before main runs; src/stack.rs reads the high-water mark. */
