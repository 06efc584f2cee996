// The inspect module (docs/architecture.md): deviation from a reference, defects, verdicts.
namespace inspect3d::inspect {}
