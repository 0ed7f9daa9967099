// Temporary: navcal_tools needs one source until its first shared file lands.
