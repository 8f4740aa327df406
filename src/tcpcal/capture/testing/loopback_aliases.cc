// Test support: makes 127.0.0.2 ... 127.0.0.(1 + kNumAliases) look like addresses of `lo` to
// the code of this process, so that several Aravis fake GigE Vision cameras can run side by
// side, one per address (each binds the GVCP port 3956 on its interface's address).
//
// Linux routes all of 127.0.0.0/8 to `lo` and lets a socket bind any of it, but getifaddrs()
// lists only 127.0.0.1; Aravis's fake camera (arv_gv_fake_camera_new(address, ...)) and its
// device discovery take their interfaces from getifaddrs(). Adding the addresses with
// `ip addr add` needs root (CAP_NET_ADMIN), which the CI machine does not give, so this file
// interposes getifaddrs()/freeifaddrs() for this test executable only: the real list, followed
// by one entry "lo" per alias (netmask 255.0.0.0, flags UP|LOOPBACK|RUNNING). Nothing outside
// the process changes. The executable's definitions win over glibc's because the dynamic
// linker looks in the executable first, and libaravis calls them through its PLT.
#include <arpa/inet.h>
#include <dlfcn.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <netinet/in.h>

#include <cstdlib>

namespace {

constexpr int kNumAliases = 16;

struct Alias {
  ifaddrs node;
  sockaddr_in address;
  sockaddr_in netmask;
  sockaddr_in broadcast;
};
// Our entries' ifa_name points here: that pointer tells them from glibc's.
char kAliasName[] = "lo";

Alias* NewAlias(int host) {
  auto* a = static_cast<Alias*>(std::calloc(1, sizeof(Alias)));
  if (a == nullptr) return nullptr;
  a->address.sin_family = AF_INET;
  a->address.sin_addr.s_addr = htonl((127u << 24) | static_cast<unsigned>(host));
  a->netmask.sin_family = AF_INET;
  a->netmask.sin_addr.s_addr = htonl(0xff000000u);
  a->broadcast = a->address;
  a->node.ifa_name = kAliasName;
  a->node.ifa_flags = IFF_UP | IFF_LOOPBACK | IFF_RUNNING;
  a->node.ifa_addr = reinterpret_cast<sockaddr*>(&a->address);
  a->node.ifa_netmask = reinterpret_cast<sockaddr*>(&a->netmask);
  a->node.ifa_ifu.ifu_broadaddr = reinterpret_cast<sockaddr*>(&a->broadcast);
  return a;
}

}  // namespace

extern "C" int getifaddrs(ifaddrs** list) {
  using Fn = int (*)(ifaddrs**);
  static const Fn real = reinterpret_cast<Fn>(dlsym(RTLD_NEXT, "getifaddrs"));
  const int result = real(list);
  if (result != 0) return result;
  ifaddrs** tail = list;
  while (*tail != nullptr) tail = &(*tail)->ifa_next;
  for (int i = 0; i < kNumAliases; ++i) {
    Alias* alias = NewAlias(2 + i);
    if (alias == nullptr) break;
    *tail = &alias->node;
    tail = &alias->node.ifa_next;
  }
  return 0;
}

extern "C" void freeifaddrs(ifaddrs* list) {
  using Fn = void (*)(ifaddrs*);
  static const Fn real = reinterpret_cast<Fn>(dlsym(RTLD_NEXT, "freeifaddrs"));
  // The aliases are the tail of the list (appended above): cut them off and free them.
  ifaddrs** link = &list;
  while (*link != nullptr && (*link)->ifa_name != kAliasName) link = &(*link)->ifa_next;
  ifaddrs* alias = *link;
  *link = nullptr;
  while (alias != nullptr) {
    ifaddrs* next = alias->ifa_next;
    std::free(alias);
    alias = next;
  }
  if (list != nullptr) real(list);
}
