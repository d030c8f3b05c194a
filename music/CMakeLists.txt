# The interactive music engine, short-cue banks and acid loops (issues: music, banks, loops) will live here.
