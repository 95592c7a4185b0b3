/*
 * haac_od.c - the drive's CANopen object dictionary: table, limits, defaults.
 * Generated from firmware/proto/haac_od.toml by `make gen` (host/haac/proto/od.py);
 * do not edit: tests/host/test_canopen_od.py fails when it is stale.
 */
#include <stddef.h>
#include <string.h>
#include "haac_od.h"

static const haac_od_rom_t rom = {
    0x20192u,
    "HAAC joint drive",
    "1.0",
    0u,
    0x48414143u,
    0x10000u,
    0,
    0x280u,
};

static const co_od_limit_t limits[] = {
    {0, 0}, /* 0: no limit */
    {0LL, 8LL},
    {1LL, 255LL},
    {0LL, 1LL},
    {0LL, 5LL},
    {0LL, 7LL},
    {0LL, 2LL},
    {1LL, 8LL},
    {0LL, 100LL},
    {1LL, 65535LL},
    {1LL, 4LL},
    {0LL, 0LL},
    {1LL, 1000000LL},
    {0LL, 1000000LL},
    {0LL, 3LL},
    {1LL, 4294967295LL},
};

static const co_od_entry_t entries[HAAC_OD_ENTRY_COUNT] = {
    {0x1000u, 0x00u, 0x07u, CO_F_READ, CO_LOC_ROM, 4u, 0u, (uint16_t)offsetof(haac_od_rom_t, device_type)}, /* Device type */
    {0x1001u, 0x00u, 0x05u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 1u, 0u, (uint16_t)offsetof(haac_od_ram_t, error_register)}, /* Error register */
    {0x1003u, 0x00u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_RAM, 1u, 1u, (uint16_t)offsetof(haac_od_ram_t, error_field.count)}, /* Number of entries */
    {0x1003u, 0x01u, 0x07u, CO_F_READ | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, error_field.value[0])}, /* Standard error field 1 */
    {0x1003u, 0x02u, 0x07u, CO_F_READ | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, error_field.value[1])}, /* Standard error field 2 */
    {0x1003u, 0x03u, 0x07u, CO_F_READ | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, error_field.value[2])}, /* Standard error field 3 */
    {0x1003u, 0x04u, 0x07u, CO_F_READ | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, error_field.value[3])}, /* Standard error field 4 */
    {0x1003u, 0x05u, 0x07u, CO_F_READ | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, error_field.value[4])}, /* Standard error field 5 */
    {0x1003u, 0x06u, 0x07u, CO_F_READ | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, error_field.value[5])}, /* Standard error field 6 */
    {0x1003u, 0x07u, 0x07u, CO_F_READ | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, error_field.value[6])}, /* Standard error field 7 */
    {0x1003u, 0x08u, 0x07u, CO_F_READ | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, error_field.value[7])}, /* Standard error field 8 */
    {0x1005u, 0x00u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, sync_cob_id)}, /* COB-ID SYNC */
    {0x1008u, 0x00u, 0x09u, CO_F_READ, CO_LOC_ROM, 16u, 0u, (uint16_t)offsetof(haac_od_rom_t, device_name)}, /* Manufacturer device name */
    {0x1009u, 0x00u, 0x09u, CO_F_READ, CO_LOC_APP, 24u, 0u, 0u}, /* Manufacturer hardware version */
    {0x100Au, 0x00u, 0x09u, CO_F_READ, CO_LOC_ROM, 3u, 0u, (uint16_t)offsetof(haac_od_rom_t, software_version)}, /* Manufacturer software version */
    {0x1010u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 3u}, /* Highest sub-index supported */
    {0x1010u, 0x01u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Save all parameters */
    {0x1010u, 0x02u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Save communication parameters */
    {0x1010u, 0x03u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Save application parameters */
    {0x1011u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 3u}, /* Highest sub-index supported */
    {0x1011u, 0x01u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Restore all default parameters */
    {0x1011u, 0x02u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Restore communication default parameters */
    {0x1011u, 0x03u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Restore application default parameters */
    {0x1014u, 0x00u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK | CO_F_NODEID, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, emcy_cob_id)}, /* COB-ID EMCY */
    {0x1015u, 0x00u, 0x06u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM, CO_LOC_RAM, 2u, 0u, (uint16_t)offsetof(haac_od_ram_t, emcy_inhibit_100us)}, /* Inhibit time EMCY */
    {0x1016u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x1016u, 0x01u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, hb_consumer.value[0])}, /* Consumer heartbeat time 1 */
    {0x1016u, 0x02u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, hb_consumer.value[1])}, /* Consumer heartbeat time 2 */
    {0x1017u, 0x00u, 0x06u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 2u, 0u, (uint16_t)offsetof(haac_od_ram_t, hb_producer_ms)}, /* Producer heartbeat time */
    {0x1018u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 4u}, /* Highest sub-index supported */
    {0x1018u, 0x01u, 0x07u, CO_F_READ, CO_LOC_ROM, 4u, 0u, (uint16_t)offsetof(haac_od_rom_t, identity_vendor_id)}, /* Vendor-ID */
    {0x1018u, 0x02u, 0x07u, CO_F_READ, CO_LOC_ROM, 4u, 0u, (uint16_t)offsetof(haac_od_rom_t, identity_product_code)}, /* Product code */
    {0x1018u, 0x03u, 0x07u, CO_F_READ, CO_LOC_ROM, 4u, 0u, (uint16_t)offsetof(haac_od_rom_t, identity_revision_number)}, /* Revision number */
    {0x1018u, 0x04u, 0x07u, CO_F_READ, CO_LOC_APP, 4u, 0u, 0u}, /* Serial number */
    {0x1019u, 0x00u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 1u, 0u, (uint16_t)offsetof(haac_od_ram_t, sync_overflow)}, /* Synchronous counter overflow value */
    {0x1200u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x1200u, 0x01u, 0x07u, CO_F_READ | CO_F_NODEID, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, sdo_server.cob_id_rx)}, /* COB-ID client to server */
    {0x1200u, 0x02u, 0x07u, CO_F_READ | CO_F_NODEID, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, sdo_server.cob_id_tx)}, /* COB-ID server to client */
    {0x1400u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x1400u, 0x01u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK | CO_F_NODEID, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_comm[0].cob_id)}, /* COB-ID used by RPDO */
    {0x1400u, 0x02u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 1u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_comm[0].type)}, /* Transmission type */
    {0x1401u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x1401u, 0x01u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK | CO_F_NODEID, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_comm[1].cob_id)}, /* COB-ID used by RPDO */
    {0x1401u, 0x02u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 1u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_comm[1].type)}, /* Transmission type */
    {0x1402u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x1402u, 0x01u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK | CO_F_NODEID, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_comm[2].cob_id)}, /* COB-ID used by RPDO */
    {0x1402u, 0x02u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 1u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_comm[2].type)}, /* Transmission type */
    {0x1403u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x1403u, 0x01u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK | CO_F_NODEID, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_comm[3].cob_id)}, /* COB-ID used by RPDO */
    {0x1403u, 0x02u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 1u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_comm[3].type)}, /* Transmission type */
    {0x1600u, 0x00u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 1u, 1u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[0].count)}, /* Number of mapped objects */
    {0x1600u, 0x01u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[0].value[0])}, /* Mapped object 1 */
    {0x1600u, 0x02u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[0].value[1])}, /* Mapped object 2 */
    {0x1600u, 0x03u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[0].value[2])}, /* Mapped object 3 */
    {0x1600u, 0x04u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[0].value[3])}, /* Mapped object 4 */
    {0x1600u, 0x05u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[0].value[4])}, /* Mapped object 5 */
    {0x1600u, 0x06u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[0].value[5])}, /* Mapped object 6 */
    {0x1600u, 0x07u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[0].value[6])}, /* Mapped object 7 */
    {0x1600u, 0x08u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[0].value[7])}, /* Mapped object 8 */
    {0x1601u, 0x00u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 1u, 1u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[1].count)}, /* Number of mapped objects */
    {0x1601u, 0x01u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[1].value[0])}, /* Mapped object 1 */
    {0x1601u, 0x02u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[1].value[1])}, /* Mapped object 2 */
    {0x1601u, 0x03u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[1].value[2])}, /* Mapped object 3 */
    {0x1601u, 0x04u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[1].value[3])}, /* Mapped object 4 */
    {0x1601u, 0x05u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[1].value[4])}, /* Mapped object 5 */
    {0x1601u, 0x06u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[1].value[5])}, /* Mapped object 6 */
    {0x1601u, 0x07u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[1].value[6])}, /* Mapped object 7 */
    {0x1601u, 0x08u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[1].value[7])}, /* Mapped object 8 */
    {0x1602u, 0x00u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 1u, 1u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[2].count)}, /* Number of mapped objects */
    {0x1602u, 0x01u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[2].value[0])}, /* Mapped object 1 */
    {0x1602u, 0x02u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[2].value[1])}, /* Mapped object 2 */
    {0x1602u, 0x03u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[2].value[2])}, /* Mapped object 3 */
    {0x1602u, 0x04u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[2].value[3])}, /* Mapped object 4 */
    {0x1602u, 0x05u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[2].value[4])}, /* Mapped object 5 */
    {0x1602u, 0x06u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[2].value[5])}, /* Mapped object 6 */
    {0x1602u, 0x07u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[2].value[6])}, /* Mapped object 7 */
    {0x1602u, 0x08u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[2].value[7])}, /* Mapped object 8 */
    {0x1603u, 0x00u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 1u, 1u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[3].count)}, /* Number of mapped objects */
    {0x1603u, 0x01u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[3].value[0])}, /* Mapped object 1 */
    {0x1603u, 0x02u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[3].value[1])}, /* Mapped object 2 */
    {0x1603u, 0x03u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[3].value[2])}, /* Mapped object 3 */
    {0x1603u, 0x04u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[3].value[3])}, /* Mapped object 4 */
    {0x1603u, 0x05u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[3].value[4])}, /* Mapped object 5 */
    {0x1603u, 0x06u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[3].value[5])}, /* Mapped object 6 */
    {0x1603u, 0x07u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[3].value[6])}, /* Mapped object 7 */
    {0x1603u, 0x08u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, rpdo_map[3].value[7])}, /* Mapped object 8 */
    {0x1800u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 6u}, /* Highest sub-index supported */
    {0x1800u, 0x01u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK | CO_F_NODEID, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_comm[0].cob_id)}, /* COB-ID used by TPDO */
    {0x1800u, 0x02u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 1u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_comm[0].type)}, /* Transmission type */
    {0x1800u, 0x03u, 0x06u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 2u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_comm[0].inhibit_100us)}, /* Inhibit time */
    {0x1800u, 0x05u, 0x06u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 2u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_comm[0].event_ms)}, /* Event timer */
    {0x1800u, 0x06u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 1u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_comm[0].sync_start)}, /* SYNC start value */
    {0x1801u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 6u}, /* Highest sub-index supported */
    {0x1801u, 0x01u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK | CO_F_NODEID, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_comm[1].cob_id)}, /* COB-ID used by TPDO */
    {0x1801u, 0x02u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 1u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_comm[1].type)}, /* Transmission type */
    {0x1801u, 0x03u, 0x06u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 2u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_comm[1].inhibit_100us)}, /* Inhibit time */
    {0x1801u, 0x05u, 0x06u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 2u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_comm[1].event_ms)}, /* Event timer */
    {0x1801u, 0x06u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 1u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_comm[1].sync_start)}, /* SYNC start value */
    {0x1802u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 6u}, /* Highest sub-index supported */
    {0x1802u, 0x01u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK | CO_F_NODEID, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_comm[2].cob_id)}, /* COB-ID used by TPDO */
    {0x1802u, 0x02u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 1u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_comm[2].type)}, /* Transmission type */
    {0x1802u, 0x03u, 0x06u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 2u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_comm[2].inhibit_100us)}, /* Inhibit time */
    {0x1802u, 0x05u, 0x06u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 2u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_comm[2].event_ms)}, /* Event timer */
    {0x1802u, 0x06u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 1u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_comm[2].sync_start)}, /* SYNC start value */
    {0x1803u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 6u}, /* Highest sub-index supported */
    {0x1803u, 0x01u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK | CO_F_NODEID, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_comm[3].cob_id)}, /* COB-ID used by TPDO */
    {0x1803u, 0x02u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 1u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_comm[3].type)}, /* Transmission type */
    {0x1803u, 0x03u, 0x06u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 2u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_comm[3].inhibit_100us)}, /* Inhibit time */
    {0x1803u, 0x05u, 0x06u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 2u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_comm[3].event_ms)}, /* Event timer */
    {0x1803u, 0x06u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 1u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_comm[3].sync_start)}, /* SYNC start value */
    {0x1A00u, 0x00u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 1u, 1u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[0].count)}, /* Number of mapped objects */
    {0x1A00u, 0x01u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[0].value[0])}, /* Mapped object 1 */
    {0x1A00u, 0x02u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[0].value[1])}, /* Mapped object 2 */
    {0x1A00u, 0x03u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[0].value[2])}, /* Mapped object 3 */
    {0x1A00u, 0x04u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[0].value[3])}, /* Mapped object 4 */
    {0x1A00u, 0x05u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[0].value[4])}, /* Mapped object 5 */
    {0x1A00u, 0x06u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[0].value[5])}, /* Mapped object 6 */
    {0x1A00u, 0x07u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[0].value[6])}, /* Mapped object 7 */
    {0x1A00u, 0x08u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[0].value[7])}, /* Mapped object 8 */
    {0x1A01u, 0x00u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 1u, 1u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[1].count)}, /* Number of mapped objects */
    {0x1A01u, 0x01u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[1].value[0])}, /* Mapped object 1 */
    {0x1A01u, 0x02u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[1].value[1])}, /* Mapped object 2 */
    {0x1A01u, 0x03u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[1].value[2])}, /* Mapped object 3 */
    {0x1A01u, 0x04u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[1].value[3])}, /* Mapped object 4 */
    {0x1A01u, 0x05u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[1].value[4])}, /* Mapped object 5 */
    {0x1A01u, 0x06u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[1].value[5])}, /* Mapped object 6 */
    {0x1A01u, 0x07u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[1].value[6])}, /* Mapped object 7 */
    {0x1A01u, 0x08u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[1].value[7])}, /* Mapped object 8 */
    {0x1A02u, 0x00u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 1u, 1u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[2].count)}, /* Number of mapped objects */
    {0x1A02u, 0x01u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[2].value[0])}, /* Mapped object 1 */
    {0x1A02u, 0x02u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[2].value[1])}, /* Mapped object 2 */
    {0x1A02u, 0x03u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[2].value[2])}, /* Mapped object 3 */
    {0x1A02u, 0x04u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[2].value[3])}, /* Mapped object 4 */
    {0x1A02u, 0x05u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[2].value[4])}, /* Mapped object 5 */
    {0x1A02u, 0x06u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[2].value[5])}, /* Mapped object 6 */
    {0x1A02u, 0x07u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[2].value[6])}, /* Mapped object 7 */
    {0x1A02u, 0x08u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[2].value[7])}, /* Mapped object 8 */
    {0x1A03u, 0x00u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 1u, 1u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[3].count)}, /* Number of mapped objects */
    {0x1A03u, 0x01u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[3].value[0])}, /* Mapped object 1 */
    {0x1A03u, 0x02u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[3].value[1])}, /* Mapped object 2 */
    {0x1A03u, 0x03u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[3].value[2])}, /* Mapped object 3 */
    {0x1A03u, 0x04u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[3].value[3])}, /* Mapped object 4 */
    {0x1A03u, 0x05u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[3].value[4])}, /* Mapped object 5 */
    {0x1A03u, 0x06u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[3].value[5])}, /* Mapped object 6 */
    {0x1A03u, 0x07u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[3].value[6])}, /* Mapped object 7 */
    {0x1A03u, 0x08u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, tpdo_map[3].value[7])}, /* Mapped object 8 */
    {0x1F50u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 1u}, /* Highest sub-index supported */
    {0x1F50u, 0x01u, 0x0Fu, CO_F_WRITE, CO_LOC_APP, 0u, 0u, 0u}, /* Program data 1 */
    {0x1F51u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 1u}, /* Highest sub-index supported */
    {0x1F51u, 0x01u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 1u, 0u, 0u}, /* Program control 1 */
    {0x1F56u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 1u}, /* Highest sub-index supported */
    {0x1F56u, 0x01u, 0x07u, CO_F_READ, CO_LOC_APP, 4u, 0u, 0u}, /* Program software identification 1 */
    {0x1F57u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 1u}, /* Highest sub-index supported */
    {0x1F57u, 0x01u, 0x07u, CO_F_READ, CO_LOC_APP, 4u, 0u, 0u}, /* Flash status identification 1 */
    {0x2000u, 0x00u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 1u, 2u, (uint16_t)offsetof(haac_od_ram_t, node_id)}, /* Node-ID */
    {0x2001u, 0x00u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM, CO_LOC_RAM, 1u, 3u, (uint16_t)offsetof(haac_od_ram_t, protocol)}, /* Protocol */
    {0x2002u, 0x00u, 0x05u, CO_F_READ, CO_LOC_RAM, 1u, 0u, (uint16_t)offsetof(haac_od_ram_t, param_source)}, /* Parameter source */
    {0x2003u, 0x00u, 0x09u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP, CO_LOC_RAM, 24u, 0u, (uint16_t)offsetof(haac_od_ram_t, label)}, /* Drive label */
    {0x2004u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 6u}, /* Highest sub-index supported */
    {0x2004u, 0x01u, 0x05u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 1u, 0u, (uint16_t)offsetof(haac_od_ram_t, drive_status.state)}, /* Drive state */
    {0x2004u, 0x02u, 0x05u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 1u, 0u, (uint16_t)offsetof(haac_od_ram_t, drive_status.fault)}, /* Fault code */
    {0x2004u, 0x03u, 0x04u, CO_F_READ, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, drive_status.fault_detail)}, /* Fault detail */
    {0x2004u, 0x04u, 0x07u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, drive_status.steps)}, /* Control steps */
    {0x2004u, 0x05u, 0x07u, CO_F_READ, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, drive_status.sensor_late)}, /* Cycles without a sensor set */
    {0x2004u, 0x06u, 0x07u, CO_F_READ, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, drive_status.sync_lost)}, /* Lost SYNC cycles */
    {0x2005u, 0x00u, 0x06u, CO_F_READ | CO_F_WRITE | CO_F_STORE_COMM | CO_F_HOOK, CO_LOC_RAM, 2u, 0u, (uint16_t)offsetof(haac_od_ram_t, bit_rate_kbit)}, /* CAN bit rate */
    {0x2006u, 0x00u, 0x0Fu, CO_F_READ | CO_F_WRITE, CO_LOC_APP, 0u, 0u, 0u}, /* Parameter record */
    {0x2008u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 4u}, /* Highest sub-index supported */
    {0x2008u, 0x01u, 0x07u, CO_F_READ, CO_LOC_APP, 4u, 0u, 0u}, /* Version */
    {0x2008u, 0x02u, 0x05u, CO_F_READ, CO_LOC_APP, 1u, 0u, 0u}, /* Running slot */
    {0x2008u, 0x03u, 0x05u, CO_F_READ, CO_LOC_APP, 1u, 0u, 0u}, /* Trial */
    {0x2008u, 0x04u, 0x05u, CO_F_READ, CO_LOC_APP, 1u, 0u, 0u}, /* Boot reason */
    {0x2009u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2009u, 0x01u, 0x0Fu, CO_F_READ, CO_LOC_APP, 0u, 0u, 0u}, /* Capture */
    {0x2009u, 0x02u, 0x0Fu, CO_F_READ, CO_LOC_APP, 0u, 0u, 0u}, /* Post-mortem record */
    {0x200Au, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 19u}, /* Highest sub-index supported */
    {0x200Au, 0x01u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Channel 1 source */
    {0x200Au, 0x02u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Channel 2 source */
    {0x200Au, 0x03u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Channel 3 source */
    {0x200Au, 0x04u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Channel 4 source */
    {0x200Au, 0x05u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Channel 5 source */
    {0x200Au, 0x06u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Channel 6 source */
    {0x200Au, 0x07u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Channel 7 source */
    {0x200Au, 0x08u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Channel 8 source */
    {0x200Au, 0x09u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 1u, 4u, 0u}, /* Trigger */
    {0x200Au, 0x0Au, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 1u, 5u, 0u}, /* Trigger channel */
    {0x200Au, 0x0Bu, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 1u, 6u, 0u}, /* Trigger direction */
    {0x200Au, 0x0Cu, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trigger level */
    {0x200Au, 0x0Du, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 1u, 7u, 0u}, /* Channels */
    {0x200Au, 0x0Eu, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 1u, 3u, 0u}, /* Mode */
    {0x200Au, 0x0Fu, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 1u, 8u, 0u}, /* Pre-trigger */
    {0x200Au, 0x10u, 0x06u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 2u, 9u, 0u}, /* Decimation */
    {0x200Au, 0x11u, 0x05u, CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 1u, 10u, 0u}, /* Command */
    {0x200Au, 0x12u, 0x05u, CO_F_READ, CO_LOC_APP, 1u, 0u, 0u}, /* State */
    {0x200Au, 0x13u, 0x07u, CO_F_READ, CO_LOC_APP, 4u, 0u, 0u}, /* Records */
    {0x2010u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 4u}, /* Highest sub-index supported */
    {0x2010u, 0x01u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 1u, 0u, 0u}, /* Controller kind */
    {0x2010u, 0x02u, 0x05u, CO_F_READ, CO_LOC_APP, 1u, 0u, 0u}, /* Model */
    {0x2010u, 0x03u, 0x05u, CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 1u, 0u, 0u}, /* Load preset */
    {0x2010u, 0x04u, 0x05u, CO_F_READ, CO_LOC_APP, 1u, 0u, 0u}, /* Numeric backend */
    {0x2011u, 0x00u, 0x05u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_RAM, 1u, 11u, (uint16_t)offsetof(haac_od_ram_t, reference_source)}, /* Reference source */
    {0x2020u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 4u}, /* Highest sub-index supported */
    {0x2020u, 0x01u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_RAM, 4u, 12u, (uint16_t)offsetof(haac_od_ram_t, supervision.comm_timeout_periods)}, /* Communication timeout */
    {0x2020u, 0x02u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_RAM, 4u, 13u, (uint16_t)offsetof(haac_od_ram_t, supervision.comm_timeout_wall_periods)}, /* Communication timeout, wall clock */
    {0x2020u, 0x03u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, supervision.sensor_jump_q16)}, /* Sensor jump limit */
    {0x2020u, 0x04u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_RAM, 4u, 13u, (uint16_t)offsetof(haac_od_ram_t, supervision.sensor_frozen_sets)}, /* Frozen sensor sets */
    {0x2101u, 0x00u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* PeriodUs */
    {0x2102u, 0x00u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Features */
    {0x2103u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2103u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Lambda 1 */
    {0x2103u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Lambda 2 */
    {0x2104u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 4u}, /* Highest sub-index supported */
    {0x2104u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* AdaptGain 1 */
    {0x2104u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* AdaptGain 2 */
    {0x2104u, 0x03u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* AdaptGain 3 */
    {0x2104u, 0x04u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* AdaptGain 4 */
    {0x2105u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 4u}, /* Highest sub-index supported */
    {0x2105u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* PHat0 1 */
    {0x2105u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* PHat0 2 */
    {0x2105u, 0x03u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* PHat0 3 */
    {0x2105u, 0x04u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* PHat0 4 */
    {0x2106u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 4u}, /* Highest sub-index supported */
    {0x2106u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* PMin 1 */
    {0x2106u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* PMin 2 */
    {0x2106u, 0x03u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* PMin 3 */
    {0x2106u, 0x04u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* PMin 4 */
    {0x2107u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 4u}, /* Highest sub-index supported */
    {0x2107u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* PMax 1 */
    {0x2107u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* PMax 2 */
    {0x2107u, 0x03u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* PMax 3 */
    {0x2107u, 0x04u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* PMax 4 */
    {0x2108u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2108u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* TorqueMaxNm 1 */
    {0x2108u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* TorqueMaxNm 2 */
    {0x2109u, 0x00u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* QLimitRad */
    {0x210Au, 0x00u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* QdotLimitRadS */
    {0x210Bu, 0x00u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* QddotLimitRadS2 */
    {0x210Cu, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x210Cu, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Kf 1 */
    {0x210Cu, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Kf 2 */
    {0x210Du, 0x00u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Kappa1 */
    {0x210Eu, 0x00u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Kappa2Scale */
    {0x210Fu, 0x00u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Kappa2Delta */
    {0x2110u, 0x00u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Kappa2WindowS */
    {0x2111u, 0x00u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Kappa2Max */
    {0x2112u, 0x00u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Kappa2Source */
    {0x2113u, 0x00u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* QddotFilterHz */
    {0x2114u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2114u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* ZMaxNm 1 */
    {0x2114u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* ZMaxNm 2 */
    {0x2115u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2115u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* StInertiaKgm2 1 */
    {0x2115u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* StInertiaKgm2 2 */
    {0x2116u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2116u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Kp 1 */
    {0x2116u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Kp 2 */
    {0x2117u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2117u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Kd 1 */
    {0x2117u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Kd 2 */
    {0x2118u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 4u}, /* Highest sub-index supported */
    {0x2118u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* SmacPbar 1 */
    {0x2118u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* SmacPbar 2 */
    {0x2118u, 0x03u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* SmacPbar 3 */
    {0x2118u, 0x04u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* SmacPbar 4 */
    {0x2119u, 0x00u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* SmacPhiOffset */
    {0x211Au, 0x00u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* SmacZetaOffset */
    {0x2201u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2201u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory AmpRad 1 */
    {0x2201u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory AmpRad 2 */
    {0x2202u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2202u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FreqHz 1 */
    {0x2202u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FreqHz 2 */
    {0x2203u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2203u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory PhaseRad 1 */
    {0x2203u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory PhaseRad 2 */
    {0x2204u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2204u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory OffsetRad 1 */
    {0x2204u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory OffsetRad 2 */
    {0x2205u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2205u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory RateRadS 1 */
    {0x2205u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory RateRadS 2 */
    {0x2206u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2206u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FourierHz 1 */
    {0x2206u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FourierHz 2 */
    {0x2207u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2207u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FourierA1 1 */
    {0x2207u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FourierA1 2 */
    {0x2208u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2208u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FourierA2 1 */
    {0x2208u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FourierA2 2 */
    {0x2209u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2209u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FourierA3 1 */
    {0x2209u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FourierA3 2 */
    {0x220Au, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x220Au, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FourierA4 1 */
    {0x220Au, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FourierA4 2 */
    {0x220Bu, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x220Bu, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FourierA5 1 */
    {0x220Bu, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FourierA5 2 */
    {0x220Cu, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x220Cu, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FourierB1 1 */
    {0x220Cu, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FourierB1 2 */
    {0x220Du, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x220Du, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FourierB2 1 */
    {0x220Du, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FourierB2 2 */
    {0x220Eu, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x220Eu, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FourierB3 1 */
    {0x220Eu, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FourierB3 2 */
    {0x220Fu, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x220Fu, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FourierB4 1 */
    {0x220Fu, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FourierB4 2 */
    {0x2210u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2210u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FourierB5 1 */
    {0x2210u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory FourierB5 2 */
    {0x2211u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2211u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory ExcAmpNm 1 */
    {0x2211u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory ExcAmpNm 2 */
    {0x2212u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2212u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory ExcPeriodSteps 1 */
    {0x2212u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory ExcPeriodSteps 2 */
    {0x2213u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2213u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory ExcLineLo 1 */
    {0x2213u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory ExcLineLo 2 */
    {0x2214u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2214u, 0x01u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory ExcLineHi 1 */
    {0x2214u, 0x02u, 0x08u, CO_F_READ | CO_F_WRITE | CO_F_HOOK, CO_LOC_APP, 4u, 0u, 0u}, /* Trajectory ExcLineHi 2 */
    {0x2300u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2300u, 0x01u, 0x04u, CO_F_READ | CO_F_WRITE | CO_F_RPDO | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, joint_q.value[0])}, /* Joint position input 1 */
    {0x2300u, 0x02u, 0x04u, CO_F_READ | CO_F_WRITE | CO_F_RPDO | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, joint_q.value[1])}, /* Joint position input 2 */
    {0x2301u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2301u, 0x01u, 0x04u, CO_F_READ | CO_F_WRITE | CO_F_RPDO | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, joint_qdot.value[0])}, /* Joint velocity input 1 */
    {0x2301u, 0x02u, 0x04u, CO_F_READ | CO_F_WRITE | CO_F_RPDO | CO_F_HOOK, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, joint_qdot.value[1])}, /* Joint velocity input 2 */
    {0x2310u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2310u, 0x01u, 0x10u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 3u, 0u, (uint16_t)offsetof(haac_od_ram_t, torque_demand.value[0])}, /* Torque demand 1 */
    {0x2310u, 0x02u, 0x10u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 3u, 0u, (uint16_t)offsetof(haac_od_ram_t, torque_demand.value[1])}, /* Torque demand 2 */
    {0x2320u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2320u, 0x01u, 0x08u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, telem_s.value[0])}, /* Sliding variable 1 */
    {0x2320u, 0x02u, 0x08u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, telem_s.value[1])}, /* Sliding variable 2 */
    {0x2321u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 4u}, /* Highest sub-index supported */
    {0x2321u, 0x01u, 0x08u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, telem_p_hat.value[0])}, /* Parameter estimate 1 */
    {0x2321u, 0x02u, 0x08u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, telem_p_hat.value[1])}, /* Parameter estimate 2 */
    {0x2321u, 0x03u, 0x08u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, telem_p_hat.value[2])}, /* Parameter estimate 3 */
    {0x2321u, 0x04u, 0x08u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, telem_p_hat.value[3])}, /* Parameter estimate 4 */
    {0x2322u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x2322u, 0x01u, 0x08u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, telem_kappa2.value[0])}, /* Kappa2 1 */
    {0x2322u, 0x02u, 0x08u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, telem_kappa2.value[1])}, /* Kappa2 2 */
    {0x6007u, 0x00u, 0x03u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP, CO_LOC_RAM, 2u, 14u, (uint16_t)offsetof(haac_od_ram_t, abort_connection)}, /* Abort connection option code */
    {0x603Fu, 0x00u, 0x06u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 2u, 0u, (uint16_t)offsetof(haac_od_ram_t, error_code)}, /* Error code */
    {0x6040u, 0x00u, 0x06u, CO_F_READ | CO_F_WRITE | CO_F_RPDO | CO_F_HOOK, CO_LOC_RAM, 2u, 0u, (uint16_t)offsetof(haac_od_ram_t, controlword)}, /* Controlword */
    {0x6041u, 0x00u, 0x06u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 2u, 0u, (uint16_t)offsetof(haac_od_ram_t, statusword)}, /* Statusword */
    {0x605Au, 0x00u, 0x03u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP, CO_LOC_RAM, 2u, 11u, (uint16_t)offsetof(haac_od_ram_t, quick_stop_option)}, /* Quick stop option code */
    {0x605Eu, 0x00u, 0x03u, CO_F_READ, CO_LOC_ROM, 2u, 0u, (uint16_t)offsetof(haac_od_rom_t, fault_reaction_option)}, /* Fault reaction option code */
    {0x6060u, 0x00u, 0x02u, CO_F_READ | CO_F_WRITE | CO_F_RPDO | CO_F_STORE_APP | CO_F_HOOK, CO_LOC_RAM, 1u, 0u, (uint16_t)offsetof(haac_od_ram_t, mode)}, /* Modes of operation */
    {0x6061u, 0x00u, 0x02u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 1u, 0u, (uint16_t)offsetof(haac_od_ram_t, mode_display)}, /* Modes of operation display */
    {0x6064u, 0x00u, 0x04u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, position_actual[0])}, /* Position actual value axis 1 */
    {0x606Cu, 0x00u, 0x04u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, velocity_actual[0])}, /* Velocity actual value axis 1 */
    {0x6071u, 0x00u, 0x03u, CO_F_READ | CO_F_WRITE | CO_F_RPDO, CO_LOC_RAM, 2u, 0u, (uint16_t)offsetof(haac_od_ram_t, target_torque[0])}, /* Target torque axis 1 */
    {0x6076u, 0x00u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP, CO_LOC_RAM, 4u, 15u, (uint16_t)offsetof(haac_od_ram_t, rated_torque[0])}, /* Motor rated torque axis 1 */
    {0x6077u, 0x00u, 0x03u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 2u, 0u, (uint16_t)offsetof(haac_od_ram_t, torque_actual[0])}, /* Torque actual value axis 1 */
    {0x607Au, 0x00u, 0x04u, CO_F_READ | CO_F_WRITE | CO_F_RPDO, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, target_position[0])}, /* Target position axis 1 */
    {0x60C2u, 0x00u, 0x05u, CO_F_READ, CO_LOC_INLINE, 1u, 0u, 2u}, /* Highest sub-index supported */
    {0x60C2u, 0x01u, 0x05u, CO_F_READ | CO_F_WRITE, CO_LOC_APP, 1u, 0u, 0u}, /* Interpolation time period value */
    {0x60C2u, 0x02u, 0x02u, CO_F_READ | CO_F_WRITE, CO_LOC_APP, 1u, 0u, 0u}, /* Interpolation time index */
    {0x6502u, 0x00u, 0x07u, CO_F_READ, CO_LOC_ROM, 4u, 0u, (uint16_t)offsetof(haac_od_rom_t, supported_modes)}, /* Supported drive modes */
    {0x6864u, 0x00u, 0x04u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, position_actual[1])}, /* Position actual value axis 2 */
    {0x686Cu, 0x00u, 0x04u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, velocity_actual[1])}, /* Velocity actual value axis 2 */
    {0x6871u, 0x00u, 0x03u, CO_F_READ | CO_F_WRITE | CO_F_RPDO, CO_LOC_RAM, 2u, 0u, (uint16_t)offsetof(haac_od_ram_t, target_torque[1])}, /* Target torque axis 2 */
    {0x6876u, 0x00u, 0x07u, CO_F_READ | CO_F_WRITE | CO_F_STORE_APP, CO_LOC_RAM, 4u, 15u, (uint16_t)offsetof(haac_od_ram_t, rated_torque[1])}, /* Motor rated torque axis 2 */
    {0x6877u, 0x00u, 0x03u, CO_F_READ | CO_F_TPDO, CO_LOC_RAM, 2u, 0u, (uint16_t)offsetof(haac_od_ram_t, torque_actual[1])}, /* Torque actual value axis 2 */
    {0x687Au, 0x00u, 0x04u, CO_F_READ | CO_F_WRITE | CO_F_RPDO, CO_LOC_RAM, 4u, 0u, (uint16_t)offsetof(haac_od_ram_t, target_position[1])}, /* Target position axis 2 */
};

const co_od_def_t haac_od = {entries, HAAC_OD_ENTRY_COUNT, limits, &rom, sizeof(haac_od_ram_t)};

void haac_od_defaults(haac_od_ram_t *ram, uint8_t node_id, unsigned areas)
{
    if ((areas & HAAC_OD_AREA_COMM) != 0u) {
        memset(ram, 0, offsetof(haac_od_ram_t, node_id));
        ram->sync_cob_id = 128u;
        ram->emcy_cob_id = (uint32_t)node_id + 0x80u;
        ram->hb_producer_ms = 100u;
        ram->sdo_server.cob_id_rx = (uint32_t)node_id + 0x600u;
        ram->sdo_server.cob_id_tx = (uint32_t)node_id + 0x580u;
        ram->rpdo_comm[0].cob_id = (uint32_t)node_id + 0x200u;
        ram->rpdo_comm[0].type = 255u;
        ram->rpdo_comm[1].cob_id = (uint32_t)node_id + 0x300u;
        ram->rpdo_comm[1].type = 1u;
        ram->rpdo_comm[2].cob_id = (uint32_t)node_id + 0x80000400u;
        ram->rpdo_comm[2].type = 1u;
        ram->rpdo_comm[3].cob_id = (uint32_t)node_id + 0x80000500u;
        ram->rpdo_comm[3].type = 1u;
        ram->rpdo_map[0].count = 2u;
        ram->rpdo_map[0].value[0] = 0x60400010u;
        ram->rpdo_map[0].value[1] = 0x60600008u;
        ram->rpdo_map[1].count = 2u;
        ram->rpdo_map[1].value[0] = 0x607A0020u;
        ram->rpdo_map[1].value[1] = 0x687A0020u;
        ram->rpdo_map[2].count = 2u;
        ram->rpdo_map[2].value[0] = 0x23000120u;
        ram->rpdo_map[2].value[1] = 0x23010120u;
        ram->rpdo_map[3].count = 2u;
        ram->rpdo_map[3].value[0] = 0x23000220u;
        ram->rpdo_map[3].value[1] = 0x23010220u;
        ram->tpdo_comm[0].cob_id = (uint32_t)node_id + 0x40000180u;
        ram->tpdo_comm[0].type = 255u;
        ram->tpdo_comm[1].cob_id = (uint32_t)node_id + 0x40000280u;
        ram->tpdo_comm[1].type = 1u;
        ram->tpdo_comm[2].cob_id = (uint32_t)node_id + 0xC0000380u;
        ram->tpdo_comm[2].type = 1u;
        ram->tpdo_comm[3].cob_id = (uint32_t)node_id + 0xC0000480u;
        ram->tpdo_comm[3].type = 1u;
        ram->tpdo_map[0].count = 3u;
        ram->tpdo_map[0].value[0] = 0x60410010u;
        ram->tpdo_map[0].value[1] = 0x60610008u;
        ram->tpdo_map[0].value[2] = 0x603F0010u;
        ram->tpdo_map[1].count = 3u;
        ram->tpdo_map[1].value[0] = 0x23100118u;
        ram->tpdo_map[1].value[1] = 0x23100218u;
        ram->tpdo_map[1].value[2] = 0x60410010u;
        ram->tpdo_map[2].count = 2u;
        ram->tpdo_map[2].value[0] = 0x60640020u;
        ram->tpdo_map[2].value[1] = 0x606C0020u;
        ram->tpdo_map[3].count = 2u;
        ram->tpdo_map[3].value[0] = 0x68640020u;
        ram->tpdo_map[3].value[1] = 0x686C0020u;
    }
    if ((areas & HAAC_OD_AREA_APP) != 0u) {
        memset((uint8_t *)ram + offsetof(haac_od_ram_t, node_id), 0, sizeof *ram - offsetof(haac_od_ram_t, node_id));
        ram->node_id = (uint8_t)(node_id);
        ram->bit_rate_kbit = 1000u;
        ram->supervision.comm_timeout_periods = 10u;
        ram->supervision.sensor_jump_q16 = 6554u;
        ram->supervision.sensor_frozen_sets = 20u;
        ram->abort_connection = 1;
        ram->mode = 8;
        ram->mode_display = 8;
        ram->rated_torque[0] = 0x16E360u;
        ram->rated_torque[1] = 0x927C0u;
    }
}
