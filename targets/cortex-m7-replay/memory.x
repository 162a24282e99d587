/* QEMU mps2-an500 (Cortex-M7, AN500 FPGA image): 4 MiB ZBT SSRAM1 at 0 (code, loaded by
   -kernel) and 4 MiB SSRAM2/3 at 0x2000_0000 (data; cortex-m-rt puts the stack at its end). */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM : ORIGIN = 0x20000000, LENGTH = 4M
}
