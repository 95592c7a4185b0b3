/* can_socketcan.c - hal_can.h on a raw AF_CAN socket (SocketCAN). */
#include <errno.h>
#include <fcntl.h>
#include <net/if.h>
#include <stdio.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/uio.h>
#include <unistd.h>
#include <linux/can.h>
#include <linux/can/raw.h>
#include "linux_port.h"

haac_err_t linux_can_open(hal_can_t *can, const char *ifname)
{
    struct ifreq ifr;
    struct sockaddr_can addr;
    int fd;
    int one = 1;

    memset(can, 0, sizeof *can);
    can->fd = -1;
    if (ifname == NULL || strlen(ifname) >= IFNAMSIZ) {
        fprintf(stderr, "haac-drive: bad CAN interface name\n");
        return HAAC_EINVAL;
    }
    fd = socket(PF_CAN, SOCK_RAW | SOCK_CLOEXEC, CAN_RAW);
    if (fd < 0) {
        fprintf(stderr, "haac-drive: socket(PF_CAN): %s (does this kernel have CAN support?)\n",
                strerror(errno));
        return HAAC_EIO;
    }
    memset(&ifr, 0, sizeof ifr);
    memcpy(ifr.ifr_name, ifname, strlen(ifname));
    if (ioctl(fd, SIOCGIFINDEX, &ifr) < 0) {
        fprintf(stderr, "haac-drive: CAN interface %s: %s\n", ifname, strerror(errno));
        close(fd);
        return HAAC_EIO;
    }
    memset(&addr, 0, sizeof addr);
    addr.can_family = AF_CAN;
    addr.can_ifindex = ifr.ifr_ifindex;
    if (bind(fd, (struct sockaddr *)&addr, sizeof addr) < 0) {
        fprintf(stderr, "haac-drive: bind %s: %s\n", ifname, strerror(errno));
        close(fd);
        return HAAC_EIO;
    }
    if (fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK) < 0) {
        close(fd);
        return HAAC_EIO;
    }
    /* the kernel's count of frames dropped from a full receive queue comes with each frame */
    if (setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &one, sizeof one) != 0) {
        fprintf(stderr, "haac-drive: SO_RXQ_OVFL: %s (lost frames are not counted)\n", strerror(errno));
    }
    can->fd = fd;
    return HAAC_OK;
}

void linux_can_close(hal_can_t *can)
{
    if (can->fd >= 0) {
        close(can->fd);
        can->fd = -1;
    }
}

/* Load n kernel filters on standard data frames: drop != 0 passes all but
 * these identifiers (joined, each inverted), else only these (any one). */
static haac_err_t set_filters(hal_can_t *can, const uint32_t *ids, uint32_t n, int drop)
{
    struct can_filter flt[LINUX_CAN_DROP_MAX];
    int join = drop != 0;
    uint32_t i;

    for (i = 0; i < n; i++) {
        flt[i].can_id = (ids[i] & CAN_SFF_MASK) | (drop != 0 ? CAN_INV_FILTER : 0u);
        flt[i].can_mask = CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG;
    }
    if (setsockopt(can->fd, SOL_CAN_RAW, CAN_RAW_JOIN_FILTERS, &join, sizeof join) != 0 ||
        setsockopt(can->fd, SOL_CAN_RAW, CAN_RAW_FILTER, n != 0u ? flt : NULL, (socklen_t)(n * sizeof flt[0])) != 0) {
        return HAAC_EIO;
    }
    return HAAC_OK;
}

haac_err_t linux_can_drop_ids(hal_can_t *can, const uint32_t *ids, uint32_t n)
{
    if (can == NULL || (ids == NULL && n != 0u) || n > LINUX_CAN_DROP_MAX) {
        return HAAC_EINVAL;
    }
    return n == 0u ? HAAC_OK : set_filters(can, ids, n, 1);
}

haac_err_t linux_can_accept_ids(hal_can_t *can, const uint32_t *ids, uint32_t n)
{
    if (can == NULL || (ids == NULL && n != 0u) || n > LINUX_CAN_ACCEPT_MAX) {
        return HAAC_EINVAL;
    }
    return set_filters(can, ids, n, 0);
}

haac_err_t hal_can_send(hal_can_t *can, const hal_can_frame_t *f)
{
    struct can_frame cf;
    ssize_t n;

    if (can == NULL || f == NULL || f->id > HAL_CAN_STD_ID_MAX || f->dlc > HAL_CAN_MAX_DLC) {
        return HAAC_EINVAL;
    }
    memset(&cf, 0, sizeof cf);
    cf.can_id = f->id;
    cf.can_dlc = f->dlc;
    memcpy(cf.data, f->data, f->dlc);
    n = write(can->fd, &cf, sizeof cf);
    if (n == (ssize_t)sizeof cf) {
        return HAAC_OK;
    }
    if (n < 0 && (errno == ENOBUFS || errno == EAGAIN)) {
        can->tx_full++;
        return HAAC_EOVERFLOW;
    }
    can->tx_errors++;
    return HAAC_EIO;
}

/* SocketCAN keeps the error counters in the kernel (netlink, and only for
 * real controllers: vcan has none), and a frame the socket accepted is the
 * kernel's to send; this port reports its receive errors. */
void hal_can_health(hal_can_t *can, hal_can_health_t *out)
{
    memset(out, 0, sizeof *out);
    out->state = can->fd >= 0 ? HAL_CAN_ERROR_ACTIVE : HAL_CAN_OFF;
    out->rx_dropped = can->rx_errors + can->rx_overflows;
}

/* The kernel's drop count of the socket, if msg carries it. */
static void note_overflows(hal_can_t *can, struct msghdr *msg)
{
    struct cmsghdr *c;

    for (c = CMSG_FIRSTHDR(msg); c != NULL; c = CMSG_NXTHDR(msg, c)) {
        if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
            uint32_t dropped;
            memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
            can->rx_overflows = dropped;
        }
    }
}

haac_err_t hal_can_recv(hal_can_t *can, hal_can_frame_t *f)
{
    struct can_frame cf;
    union {
        struct cmsghdr align;
        unsigned char buf[CMSG_SPACE(sizeof(uint32_t))];
    } control;
    struct iovec iov;
    struct msghdr msg;

    if (can == NULL || f == NULL) {
        return HAAC_EINVAL;
    }
    for (;;) {
        ssize_t n;
        iov.iov_base = &cf;
        iov.iov_len = sizeof cf;
        memset(&msg, 0, sizeof msg);
        msg.msg_iov = &iov;
        msg.msg_iovlen = 1;
        msg.msg_control = control.buf;
        msg.msg_controllen = sizeof control.buf;
        n = recvmsg(can->fd, &msg, 0);
        if (n < 0) {
            if (errno == EAGAIN || errno == EWOULDBLOCK) {
                return HAAC_EAGAIN;
            }
            if (errno == EINTR) {
                continue;
            }
            can->rx_errors++;
            return HAAC_EIO;
        }
        note_overflows(can, &msg);
        if (n != (ssize_t)sizeof cf) {
            can->rx_errors++;
            continue;
        }
        if ((cf.can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG)) != 0u) {
            /* extended, remote or error frames: not part of the protocol;
             * hand them on as an unknown id so that they are counted */
            f->id = 0xFFFFFFFFu;
        } else {
            f->id = cf.can_id & CAN_SFF_MASK;
        }
        f->dlc = cf.can_dlc;
        memset(f->data, 0, sizeof f->data);
        memcpy(f->data, cf.data, cf.can_dlc > 8u ? 8u : cf.can_dlc);
        return HAAC_OK;
    }
}
