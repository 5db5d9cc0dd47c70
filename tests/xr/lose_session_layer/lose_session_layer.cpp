// A test OpenXR API layer that loses the session, as a headset unplugged or a runtime
// crashing would: after PANOVIEW_XR_LOSE_AFTER frames (xrWaitFrame calls) it queues the
// session's LOSS_PENDING event, and from then on the frame calls answer
// XR_ERROR_SESSION_LOST. Everything else passes through to the runtime below.
//
// Debian's OpenXR 1.0.20 does not install the loader-layer negotiation header, so its
// structures are declared here as the OpenXR loader specification defines them.
#include <openxr/openxr.h>

#include <atomic>
#include <cstdlib>
#include <cstring>

namespace {

enum XrLoaderInterfaceStructs {
    XR_LOADER_INTERFACE_STRUCT_UNINTIALIZED = 0,
    XR_LOADER_INTERFACE_STRUCT_LOADER_INFO,
    XR_LOADER_INTERFACE_STRUCT_API_LAYER_REQUEST,
    XR_LOADER_INTERFACE_STRUCT_RUNTIME_REQUEST,
    XR_LOADER_INTERFACE_STRUCT_API_LAYER_CREATE_INFO,
    XR_LOADER_INTERFACE_STRUCT_API_LAYER_NEXT_INFO,
};

struct XrNegotiateLoaderInfo {
    XrLoaderInterfaceStructs structType;
    uint32_t structVersion;
    size_t structSize;
    uint32_t minInterfaceVersion;
    uint32_t maxInterfaceVersion;
    XrVersion minApiVersion;
    XrVersion maxApiVersion;
};

struct XrApiLayerCreateInfo;
typedef XrResult(XRAPI_PTR* PFN_xrCreateApiLayerInstance)(const XrInstanceCreateInfo*, const XrApiLayerCreateInfo*, XrInstance*);

struct XrNegotiateApiLayerRequest {
    XrLoaderInterfaceStructs structType;
    uint32_t structVersion;
    size_t structSize;
    uint32_t layerInterfaceVersion;
    XrVersion layerApiVersion;
    PFN_xrGetInstanceProcAddr getInstanceProcAddr;
    PFN_xrCreateApiLayerInstance createApiLayerInstance;
};

struct XrApiLayerNextInfo {
    XrLoaderInterfaceStructs structType;
    uint32_t structVersion;
    size_t structSize;
    char layerName[XR_MAX_API_LAYER_NAME_SIZE];
    PFN_xrGetInstanceProcAddr nextGetInstanceProcAddr;
    PFN_xrCreateApiLayerInstance nextCreateApiLayerInstance;
    XrApiLayerNextInfo* next;
};

struct XrApiLayerCreateInfo {
    XrLoaderInterfaceStructs structType;
    uint32_t structVersion;
    size_t structSize;
    void* loaderInstance;
    char settings_file_location[512];
    XrApiLayerNextInfo* nextInfo;
};

PFN_xrGetInstanceProcAddr next_gipa = nullptr;
PFN_xrPollEvent next_poll = nullptr;
PFN_xrWaitFrame next_wait = nullptr;
PFN_xrBeginFrame next_begin = nullptr;
PFN_xrEndFrame next_end = nullptr;
long lose_after = -1;
std::atomic<long> waits{0};
std::atomic<bool> lost{false}, told{false};
XrSession session_seen = XR_NULL_HANDLE;

XrResult XRAPI_PTR poll(XrInstance instance, XrEventDataBuffer* ev) {
    if (lost && !told) {
        told = true;
        auto* s = reinterpret_cast<XrEventDataSessionStateChanged*>(ev);
        std::memset(ev, 0, sizeof(*ev));
        s->type = XR_TYPE_EVENT_DATA_SESSION_STATE_CHANGED;
        s->session = session_seen;
        s->state = XR_SESSION_STATE_LOSS_PENDING;
        s->time = 0;
        return XR_SUCCESS;
    }
    return next_poll(instance, ev);
}

XrResult XRAPI_PTR wait(XrSession session, const XrFrameWaitInfo* info, XrFrameState* state) {
    session_seen = session;
    if (lost) return XR_ERROR_SESSION_LOST;
    const XrResult r = next_wait(session, info, state);
    if (lose_after >= 0 && ++waits >= lose_after) lost = true;  // this frame still completes
    return r;
}

XrResult XRAPI_PTR begin(XrSession session, const XrFrameBeginInfo* info) {
    return lost && waits > lose_after ? XR_ERROR_SESSION_LOST : next_begin(session, info);
}

XrResult XRAPI_PTR end(XrSession session, const XrFrameEndInfo* info) {
    return lost && waits > lose_after ? XR_ERROR_SESSION_LOST : next_end(session, info);
}

XrResult XRAPI_PTR gipa(XrInstance instance, const char* name, PFN_xrVoidFunction* fn) {
    if (std::strcmp(name, "xrPollEvent") == 0) return *fn = reinterpret_cast<PFN_xrVoidFunction>(&poll), XR_SUCCESS;
    if (std::strcmp(name, "xrWaitFrame") == 0) return *fn = reinterpret_cast<PFN_xrVoidFunction>(&wait), XR_SUCCESS;
    if (std::strcmp(name, "xrBeginFrame") == 0) return *fn = reinterpret_cast<PFN_xrVoidFunction>(&begin), XR_SUCCESS;
    if (std::strcmp(name, "xrEndFrame") == 0) return *fn = reinterpret_cast<PFN_xrVoidFunction>(&end), XR_SUCCESS;
    return next_gipa(instance, name, fn);
}

XrResult XRAPI_PTR create(const XrInstanceCreateInfo* info, const XrApiLayerCreateInfo* layer_info, XrInstance* instance) {
    XrApiLayerNextInfo* next = layer_info->nextInfo;
    XrApiLayerCreateInfo down = *layer_info;
    down.nextInfo = next->next;
    const XrResult r = next->nextCreateApiLayerInstance(info, &down, instance);
    if (XR_FAILED(r)) return r;
    next_gipa = next->nextGetInstanceProcAddr;
    next_gipa(*instance, "xrPollEvent", reinterpret_cast<PFN_xrVoidFunction*>(&next_poll));
    next_gipa(*instance, "xrWaitFrame", reinterpret_cast<PFN_xrVoidFunction*>(&next_wait));
    next_gipa(*instance, "xrBeginFrame", reinterpret_cast<PFN_xrVoidFunction*>(&next_begin));
    next_gipa(*instance, "xrEndFrame", reinterpret_cast<PFN_xrVoidFunction*>(&next_end));
    const char* env = std::getenv("PANOVIEW_XR_LOSE_AFTER");
    lose_after = env ? std::atol(env) : -1;
    return r;
}

}  // namespace

extern "C" __attribute__((visibility("default"))) XrResult XRAPI_PTR
xrNegotiateLoaderApiLayerInterface(const XrNegotiateLoaderInfo* loader, const char*, XrNegotiateApiLayerRequest* req) {
    if (!loader || !req || loader->structType != XR_LOADER_INTERFACE_STRUCT_LOADER_INFO ||
        req->structType != XR_LOADER_INTERFACE_STRUCT_API_LAYER_REQUEST || loader->minInterfaceVersion > 1 ||
        loader->maxInterfaceVersion < 1)
        return XR_ERROR_INITIALIZATION_FAILED;
    req->layerInterfaceVersion = 1;
    req->layerApiVersion = XR_CURRENT_API_VERSION;
    req->getInstanceProcAddr = &gipa;
    req->createApiLayerInstance = &create;
    return XR_SUCCESS;
}
