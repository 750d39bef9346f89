// placeholder so the library has a source until the stages land
namespace unfold { int library_version_major() { return 0; } }
