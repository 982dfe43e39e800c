# idl: targets are added as the component lands.
