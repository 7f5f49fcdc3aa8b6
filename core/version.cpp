// The one source of semloc_core itself; everything else comes from the layers.
namespace semloc {
const char* coreVersion() { return SEMLOC_VERSION; }
}  // namespace semloc
