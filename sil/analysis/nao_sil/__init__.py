"""nao_sil: what drives and reads the bench's runs (docs/architecture.md "The tree").

layout (where things are, one run folder's files), run (the supervisor behind sil-run),
runfolder (the readers), report/, sweep/, tune/, tools/. Each command in sil/analysis/ is a
thin wrapper over one module's main()."""
