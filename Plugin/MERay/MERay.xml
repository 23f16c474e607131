<ServerManagerConfiguration>
  <!-- The mapper behind the "ME-Ray" entry of the Volume representation's Select Mapper. The
       labels are what the Properties panel shows (its own split of "MERayMode" reads "M ERay
       Mode"); Python names come from them with the punctuation dropped: MERayMode. -->
  <ProxyGroup name="meray_mappers">
    <Proxy class="vtkPVMERayVolumeMapper"
           name="MERayVolumeMapper"
           processes="client|renderserver|dataserver">
      <Documentation>The ME-Ray volume mapper (meray) as used by the Volume
      representation.</Documentation>
      <IntVectorProperty name="MERayMode"
                         label="ME-Ray Mode"
                         command="SetMode"
                         number_of_elements="1"
                         default_values="1">
        <EnumerationDomain name="enum"><Entry text="ME" value="0" /><Entry text="EME" value="1" /></EnumerationDomain>
        <Documentation>Traversal mode. EME (default) stores no faces; ME spends memory on what the walk reads: 32-byte per-cell and per-point records in tetrahedral meshes, cached face parameters in others. Both give the same image.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="MERayIntegrator"
                         label="ME-Ray Integrator"
                         command="SetIntegrator"
                         number_of_elements="1"
                         default_values="2">
        <EnumerationDomain name="enum"><Entry text="Linear" value="0" /><Entry text="Thesis" value="1" /><Entry text="PreIntegrated" value="2" /><Entry text="Homogeneous" value="3" /><Entry text="Reference" value="4" /></EnumerationDomain>
        <Documentation>How each ray segment is integrated: PreIntegrated (default; partial pre-integration, within 1/255 of the Reference), Linear (closed form, exact to about 1e-12), Homogeneous (midpoint scalar), Thesis (Pina 2005, low order), Reference (adaptive quadrature, slow).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="MERaySkipEmptyCells"
                         label="ME-Ray Skip Empty Cells"
                         command="SetSkipEmptyCells"
                         number_of_elements="1"
                         default_values="1">
        <BooleanDomain name="bool" />
        <Documentation>Empty-space skipping: cells whose scalars all lie where the opacity is zero are neither walked nor integrated. The image stays the same.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="MERayNumberOfThreads"
                         label="ME-Ray Number Of Threads"
                         command="SetNumberOfThreads"
                         number_of_elements="1"
                         default_values="0">
        <IntRangeDomain name="range" min="0" max="1024" />
        <Documentation>Threads rendering tiles on each process; 0 (default) uses all hardware threads. The image does not depend on it.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="MERayMaximumOpacity"
                         label="ME-Ray Maximum Opacity"
                         command="SetMaximumOpacity"
                         number_of_elements="1"
                         default_values="0.99">
        <DoubleRangeDomain name="range" min="0" max="1" />
        <Documentation>Early ray termination: a ray stops once its opacity reaches this value. 1 integrates every ray fully.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MERayImageSampleDistance"
                         label="ME-Ray Image Sample Distance"
                         command="SetStillImageSampleDistance"
                         number_of_elements="1"
                         default_values="1">
        <DoubleRangeDomain name="range" min="0.1" max="100" />
        <Documentation>Distance between rays in screen pixels for still renders (1: one ray per pixel). Interactive renders use a larger distance, up to MERayInteractiveSampleDistance, chosen from the time the last render took.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MERayInteractiveSampleDistance"
                         label="ME-Ray Interactive Sample Distance"
                         command="SetMaximumImageSampleDistance"
                         number_of_elements="1"
                         default_values="4">
        <DoubleRangeDomain name="range" min="0.1" max="100" />
        <Documentation>Largest distance between rays in screen pixels during interaction (camera rotation); still renders return to MERayImageSampleDistance. Set it equal to MERayImageSampleDistance for full quality while interacting.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="MERayPreIntegrationTableSize"
                         label="ME-Ray Pre Integration Table Size"
                         command="SetPreIntegrationTableSize"
                         number_of_elements="1"
                         default_values="128">
        <IntRangeDomain name="range" min="2" max="8192" />
        <Documentation>Rows and columns of the PreIntegrated integrator's table (128: 128 KiB).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="MERayCellInterpolation"
                         label="ME-Ray Cell Interpolation"
                         command="SetCellInterpolation"
                         number_of_elements="1"
                         default_values="0">
        <EnumerationDomain name="enum"><Entry text="Faces" value="0" /><Entry text="Native" value="1" /></EnumerationDomain>
        <Documentation>Scalar inside cells that are not tetrahedra: linear between the entry and exit faces (Faces, default) or the cell's own trilinear interpolation (Native). ParaView's Volume representation tetrahedralises its input first, so this matters only for data that reaches the mapper untetrahedralised.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="MERayCellOrder"
                         label="ME-Ray Cell Order"
                         command="SetCellOrder"
                         number_of_elements="1"
                         default_values="0"
                         panel_visibility="advanced">
        <EnumerationDomain name="enum"><Entry text="Auto" value="0" /><Entry text="Input" value="1" /><Entry text="SpaceFilling" value="2" /></EnumerationDomain>
        <Documentation>The order the walk holds the cells in: along a space-filling curve of their centroids where the input's order is scattered, as a mesher's insertion order leaves it (Auto, default: consecutive cells more than 4 typical edges apart), always the input's (Input: no copy of the cells) or always the curve's (SpaceFilling). The image is the same; a reordered mesh costs a copy of its cells (about 40 bytes a tetrahedron) and renders faster.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="MERayLastImageSampleDistance"
                            label="ME-Ray Last Image Sample Distance"
                            command="GetLastImageSampleDistance"
                            information_only="1">
        <SimpleDoubleInformationHelper />
        <Documentation>Distance between rays, in pixels, of the last render on this process
        (read-only): larger than MERayImageSampleDistance after an interactive render.</Documentation>
      </DoubleVectorProperty>
      <DoubleVectorProperty name="MERayLastRenderSeconds"
                            label="ME-Ray Last Render Seconds"
                            command="GetLastRenderSeconds"
                            information_only="1">
        <SimpleDoubleInformationHelper />
        <Documentation>Wall-clock seconds of the last render on this process (read-only).</Documentation>
      </DoubleVectorProperty>
    </Proxy>
  </ProxyGroup>
  <ProxyGroup name="representations">
    <!-- ParaView 5.11's own UnstructuredGridVolumeRepresentation (Remoting/Views/Resources/
         views_and_representations.xml, BSD licence), replaced by this copy: a plugin cannot add
         an entry to a proxy's string list or change its si_class otherwise. Differences: the
         class (reports why ME-Ray has nothing to draw), the si_class (registers the ME-Ray
         mapper), "ME-Ray" in SelectMapper, the VolumeMERayMapper sub-proxy and its exposed
         properties. -->
    <RepresentationProxy class="vtkMERayUnstructuredGridVolumeRepresentation"
                         name="UnstructuredGridVolumeRepresentation"
                         processes="client|renderserver|dataserver"
                         si_class="vtkSIMERayVolumeRepresentationProxy">
      <Documentation>Representation for rendering an unstructured grid as
      volume. ParaView 5.11's definition, with ME-Ray added to the mappers.</Documentation>
      <InputProperty command="SetInputConnection"
                     name="Input">
        <DataTypeDomain composite_data_supported="1"
                        name="input_type">
          <DataType value="vtkUnstructuredGridBase" />
        </DataTypeDomain>
        <InputArrayDomain name="input_array_any">
        </InputArrayDomain>
        <Documentation>Set the input to the representation.</Documentation>
      </InputProperty>
      <IntVectorProperty command="SetVisibility"
                         default_values="1"
                         name="Visibility"
                         number_of_elements="1">
        <BooleanDomain name="bool" />
        <Documentation>Set the visibility for this
        representation.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty command="SetForceUseCache"
                         default_values="0"
                         is_internal="1"
                         name="ForceUseCache"
                         number_of_elements="1">
        <BooleanDomain name="bool" />
        <Documentation>Typically UseCache and CacheKey are updated by the View
        and representations cache based on what the view tells it. However in
        some cases we may want to force a representation to cache irrespective
        of the view (e.g. comparative views). In which case these ivars can up
        set. If ForcedCacheKey is true, it overrides UseCache and CacheKey.
        Instead, ForcedCacheKey is used.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty command="SetForcedCacheKey"
                            default_values="none"
                            is_internal="1"
                            name="ForcedCacheKey"
                            number_of_elements="1">
        <DoubleRangeDomain name="range" />
        <Documentation>Typically UseCache and CacheKey are updated by the View
        and representations cache based on what the view tells it. However in
        some cases we may want to force a representation to cache irrespective
        of the view (e.g. comparative views). In which case these ivars can up
        set. If ForcedCacheKey is true, it overrides UseCache and CacheKey.
        Instead, ForcedCacheKey is used.</Documentation>
      </DoubleVectorProperty>
      <StringVectorProperty command="SetInputArrayToProcess"
                            element_types="0 0 0 0 2"
                            name="ColorArrayName"
                            no_custom_default="1"
                            number_of_elements="5" >
        <Documentation>
          Set the array to color with. One must specify the field association and
          the array name of the array. If the array is missing, scalar coloring will
          automatically be disabled.
        </Documentation>
        <RepresentedArrayListDomain name="array_list"
                         input_domain_name="input_array_any">
          <RequiredProperties>
            <Property function="Input" name="Input" />
          </RequiredProperties>
        </RepresentedArrayListDomain>
      </StringVectorProperty>
      <IntVectorProperty command="SetUseSeparateOpacityArray"
                         default_values="0"
                         name="UseSeparateOpacityArray"
                         number_of_elements="1"
                         panel_visibility="advanced">
        <BooleanDomain name="bool"/>
        <Documentation>
          If this property is on, the Opacity Array will be used to determine the
          point gaussian sprites.
        </Documentation>
      </IntVectorProperty>
      <StringVectorProperty name="OpacityArrayName"
                            command="SelectOpacityArray"
                            number_of_elements="5"
                            element_types="0 0 0 0 2"
                            label="Volume Opacity Array"
                            panel_visibility="advanced">
        <ArrayListDomain name="array_list"
          input_domain_name="input_point_array">
          <RequiredProperties>
            <Property name="Input" function="Input"/>
          </RequiredProperties>
        </ArrayListDomain>
        <Documentation>
          This property specifies the name of the input array to map to opacity.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="ShowWidgetDecorator">
            <Property name="UseSeparateOpacityArray" function="boolean" />
          </PropertyWidgetDecorator>
        </Hints>
      </StringVectorProperty>
      <IntVectorProperty animateable="0"
                         command="SelectOpacityArrayComponent"
                         default_values="0"
                         name="OpacityComponent"
                         number_of_elements="1">
        <NumberOfComponentsDomain name="comps" enable_magnitude="1">
          <RequiredProperties>
            <Property function="Input"
                      name="Input" />
            <Property function="ArraySelection"
                      name="OpacityArrayName" />
          </RequiredProperties>
        </NumberOfComponentsDomain>
        <Documentation>
          This property indicates the component of the array to be used for opacity.
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="ShowWidgetDecorator">
            <Property name="UseSeparateOpacityArray" function="boolean" />
          </PropertyWidgetDecorator>
        </Hints>
      </IntVectorProperty>

      <StringVectorProperty name="Assembly"
        command="SetActiveAssembly"
        number_of_elements="1"
        default_values="Hierarchy"
        panel_visibility="multiblock_inspector">
        <DataAssemblyListDomain name="data_assembly">
          <RequiredProperties>
            <Property function="Input" name="Input" />
          </RequiredProperties>
        </DataAssemblyListDomain>
        <Documentation>
          Select which assembly is used when specify selectors
          to choose block visibilities, block colors, etc. for composite datasets.
        </Documentation>
      </StringVectorProperty>

      <StringVectorProperty name="BlockSelectors"
        command="AddBlockSelector"
        clean_command="RemoveAllBlockSelectors"
        repeat_command="1"
        number_of_elements_per_command="1"
        panel_visibility="multiblock_inspector"
        number_of_elements="1"
        default_values="/">
        <DataAssemblyDomain name="data_assembly">
          <RequiredProperties>
            <Property function="Input" name="Input" />
            <Property function="ActiveAssembly" name="Assembly" />
          </RequiredProperties>
        </DataAssemblyDomain>
        <Documentation>
          For composite datasets, specify selectors to limit the view
          to a chosen subset of blocks.
        </Documentation>
      </StringVectorProperty>

      <DoubleVectorProperty command="SetPosition"
                            default_values="0 0 0"
                            name="Position"
                            number_of_elements="3">
        <DoubleRangeDomain name="range" />
      </DoubleVectorProperty>
      <DoubleVectorProperty command="SetScale"
                            default_values="1 1 1"
                            name="Scale"
                            number_of_elements="3">
        <DoubleRangeDomain name="range" />
      </DoubleVectorProperty>
      <DoubleVectorProperty command="SetOrientation"
                            default_values="0 0 0"
                            name="Orientation"
                            number_of_elements="3">
        <DoubleRangeDomain name="range" />
      </DoubleVectorProperty>
      <DoubleVectorProperty command="SetOrigin"
                            default_values="0 0 0"
                            name="Origin"
                            number_of_elements="3">
        <DoubleRangeDomain name="range" />
      </DoubleVectorProperty>
      <IntVectorProperty command="SetPickable"
                         default_values="1"
                         name="Pickable"
                         number_of_elements="1">
        <Hints>
          <NoDefault />
        </Hints>
        <BooleanDomain name="bool" />
      </IntVectorProperty>
      <IntVectorProperty command="SetInterpolationType"
                         default_values="1"
                         name="InterpolationType"
                         number_of_elements="1">
        <EnumerationDomain name="enum">
          <Entry text="Nearest"
                 value="0" />
          <Entry text="Linear"
                 value="1" />
        </EnumerationDomain>
      </IntVectorProperty>
      <ProxyProperty command="SetColor"
                     name="LookupTable" >
        <ProxyGroupDomain name="groups">
          <Group name="transfer_functions" />
        </ProxyGroupDomain>
      </ProxyProperty>
      <IntVectorProperty command="SetMapScalars"
                         default_values="1"
                         name="MapScalars"
                         number_of_elements="1">
        <BooleanDomain name="bool" />
        <Documentation>When enabled, LookupTable will always be
        used for scalar mapping. Otherwise, when up to 4 component
        scalars are present, the components are clamped to a valid
        color interval (0-255 for an integral type and 0.0-1.0 for a
        floating point type) and then directly used as
        color.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty command="SetMultiComponentsMapping"
                         default_values="0"
                         name="MultiComponentsMapping"
                         number_of_elements="1">
        <BooleanDomain name="bool" />
        <Hints>
          <PropertyWidgetDecorator type="MultiComponentsDecorator"
                                   components="2 4" />
        </Hints>
      </IntVectorProperty>
      <ProxyProperty command="SetScalarOpacity"
                     name="ScalarOpacityFunction" >
        <ProxyGroupDomain name="groups">
          <Group name="piecewise_functions" />
        </ProxyGroupDomain>
      </ProxyProperty>
      <StringVectorProperty command="SetActiveVolumeMapper"
                            default_values="Projected tetra"
                            name="SelectMapper"
                            number_of_elements="1">
        <Documentation>Select the volume mapper to use for Volume
        rendering. ME-Ray (the MERay plugin) ray casts the cells exactly, with
        no lost rays, in ME or EME mode.</Documentation>
        <StringListDomain name="list">
          <String value="Projected tetra" />
          <String value="Z sweep" />
          <String value="Bunyk ray cast" />
          <String value="Resample To Image" />
          <String value="ME-Ray" />
        </StringListDomain>
      </StringVectorProperty>
      <IntVectorProperty command="SetSamplingDimensions"
                         default_values="128 128 128"
                         name="SamplingDimensions"
                         number_of_elements="3">
        <IntRangeDomain name="range" min="1 1 1"/>
        <Documentation>
        How many linear samples we want along each axis
        </Documentation>
        <Hints>
          <PropertyWidgetDecorator type="GenericDecorator"
                                   mode="visibility"
                                   property="SelectMapper"
                                   value="Resample To Image" />
        </Hints>
      </IntVectorProperty>
      <DoubleVectorProperty command="SetScalarOpacityUnitDistance"
                            default_values="1"
                            name="ScalarOpacityUnitDistance"
                            number_of_elements="1">
        <BoundsDomain mode="approximate_cell_length"
                      name="bounds" >
          <RequiredProperties>
            <Property function="Input"
                      name="Input" />
          </RequiredProperties>
        </BoundsDomain>
      </DoubleVectorProperty>
      <IntVectorProperty command="SetUseDataPartitions"
                         default_values="0"
                         name="UseDataPartitions"
                         number_of_elements="1">
        <BooleanDomain name="bool" />
        <Documentation>Specify whether or not to redistribute the data when actor is translucent.
        Default is false.</Documentation>
      </IntVectorProperty>
      <SubProxy>
        <Proxy name="VolumeDummyMapper"
               proxygroup="mappers"
               proxyname="DummyVolumeMapper"></Proxy>
        <ExposedProperties>
          <Property name="RayCastFunction" />
        </ExposedProperties>
      </SubProxy>
      <SubProxy>
        <Proxy name="VolumeBunykMapper"
               proxygroup="mappers"
               proxyname="UnstructuredGridVolumeRayCastMapper"></Proxy>
        <ShareProperties subproxy="VolumeDummyMapper"></ShareProperties>
      </SubProxy>
      <SubProxy>
        <Proxy name="VolumeZSweepMapper"
               proxygroup="mappers"
               proxyname="UnstructuredGridVolumeZSweepMapper"></Proxy>
        <ShareProperties subproxy="VolumeDummyMapper"></ShareProperties>
      </SubProxy>
      <SubProxy>
        <Proxy name="VolumePTMapper"
               proxygroup="mappers"
               proxyname="ProjectedTetrahedraMapper"></Proxy>
        <ShareProperties subproxy="VolumeDummyMapper"></ShareProperties>
        <ExposedProperties>
          <Property name="UseFloatingPointFrameBuffer" />
        </ExposedProperties>
      </SubProxy>
      <SubProxy>
        <Proxy name="VolumeResampleToImageMapper"
               proxygroup="mappers"
               proxyname="UnstructuredGridResampleToImageMapper"></Proxy>
      </SubProxy>
      <SubProxy>
        <Proxy name="VolumeMERayMapper"
               proxygroup="meray_mappers"
               proxyname="MERayVolumeMapper"></Proxy>
        <ExposedProperties>
          <Property name="MERayMode" />
          <Property name="MERayIntegrator" />
          <Property name="MERaySkipEmptyCells" />
          <Property name="MERayNumberOfThreads" />
          <Property name="MERayMaximumOpacity" />
          <Property name="MERayImageSampleDistance" />
          <Property name="MERayInteractiveSampleDistance" />
          <Property name="MERayPreIntegrationTableSize" />
          <Property name="MERayCellInterpolation" />
          <Property name="MERayCellOrder" />
          <Property name="MERayLastImageSampleDistance" />
          <Property name="MERayLastRenderSeconds" />
        </ExposedProperties>
      </SubProxy>
      <!-- end of UnstructuredGridVolumeRepresentation -->
    </RepresentationProxy>

    <!-- Structured grids shown as Volume inherit the list above; the same si_class makes ME-Ray
         work there too. -->
    <RepresentationProxy class="vtkStructuredGridVolumeRepresentation"
                         name="StructuredGridVolumeRepresentation"
                         processes="client|renderserver|dataserver"
                         si_class="vtkSIMERayVolumeRepresentationProxy"
                         base_proxygroup="representations"
                         base_proxyname="UnstructuredGridVolumeRepresentation">
    </RepresentationProxy>

    <!-- ParaView 5.11's UnstructuredGridRepresentation (the display of an unstructured grid),
         replaced by this copy to expose the ME-Ray properties on the display. (An Extension
         adding the VolumeRepresentation sub-proxy again also works, but ParaView then warns about
         a deprecated call on every Show.) Difference: the "ME-Ray" property group. -->
    <PVRepresentationProxy base_proxygroup="internal_representations"
                           base_proxyname="PVRepresentationBase"
                           class="vtkPVCompositeRepresentation"
                           name="UnstructuredGridRepresentation"
                           processes="client|renderserver|dataserver">
      <Documentation>This representation is used to show unstructured grid as
      Surface/Outline/Points/Wireframe/Volume. ParaView 5.11's definition, with the
      ME-Ray properties exposed.</Documentation>
      <!-- this adds to what is already defined in PVRepresentationBase -->
      <RepresentationType subproxy="VolumeRepresentation"
                          text="Volume" />
      <InputProperty command="SetInputConnection"
                     name="Input">
        <DataTypeDomain composite_data_supported="1"
                        name="input_type">
          <DataType value="vtkUnstructuredGrid" />
          <DataType value="vtkUnstructuredGridBase" />
        </DataTypeDomain>
        <InputArrayDomain attribute_type="cell"
                          name="input_array_cell"
                          optional="1"></InputArrayDomain>
        <InputArrayDomain attribute_type="point"
                          name="input_array_point"
                          optional="1"></InputArrayDomain>
        <Documentation>Set the input to the representation.</Documentation>
      </InputProperty>
      <SubProxy>
        <Proxy name="VolumeRepresentation"
               proxygroup="representations"
               proxyname="UnstructuredGridVolumeRepresentation" />
        <ShareProperties subproxy="SurfaceRepresentation">
          <Exception name="Input" />
          <Exception name="Visibility" />
        </ShareProperties>
        <ExposedProperties>
          <PropertyGroup label="Volume Rendering">
            <Property name="ScalarOpacityFunction" />
            <Property name="ScalarOpacityUnitDistance"
                      panel_visibility="advanced" />
            <Property name="UseSeparateOpacityArray"
                      panel_visibility="advanced" />
            <Property name="OpacityArrayName"
                      panel_visibility="advanced" />
            <Property name="OpacityComponent"
                      panel_visibility="advanced" />
            <Property name="SelectMapper"
                      panel_visibility="advanced"
                      panel_visibility_default_for_representation="volume" />
            <Property name="SamplingDimensions"
                      panel_visibility="advanced"
                      panel_visibility_default_for_representation="volume"/>
            <Property name="UseFloatingPointFrameBuffer" />
            <Hints>
              <PropertyWidgetDecorator type="CompositeDecorator">
                <Expression type="or">
                  <PropertyWidgetDecorator type="GenericDecorator"
                                           mode="visibility"
                                           property="Representation"
                                           value="Volume" />
                  <PropertyWidgetDecorator type="GenericDecorator"
                                           mode="visibility"
                                           property="Representation"
                                           value="NVIDIA IndeX" />
                </Expression>
              </PropertyWidgetDecorator>
            </Hints>
          </PropertyGroup>
          <PropertyGroup label="ME-Ray">
            <Property name="MERayMode" />
            <Property name="MERayIntegrator" />
            <Property name="MERaySkipEmptyCells" />
            <Property name="MERayNumberOfThreads" />
            <Property name="MERayMaximumOpacity" />
            <Property name="MERayImageSampleDistance" />
            <Property name="MERayInteractiveSampleDistance" />
            <Property name="MERayPreIntegrationTableSize" />
            <Property name="MERayCellInterpolation" />
            <Property name="MERayCellOrder" />
            <Hints>
              <PropertyWidgetDecorator type="CompositeDecorator">
                <Expression type="and">
                  <PropertyWidgetDecorator type="GenericDecorator"
                                           mode="visibility"
                                           property="Representation"
                                           value="Volume" />
                  <PropertyWidgetDecorator type="GenericDecorator"
                                           mode="visibility"
                                           property="SelectMapper"
                                           value="ME-Ray" />
                </Expression>
              </PropertyWidgetDecorator>
            </Hints>
          </PropertyGroup>
          <Property name="MERayLastImageSampleDistance" />
          <Property name="MERayLastRenderSeconds" />
        </ExposedProperties>
      </SubProxy>
      <Hints>
        <!-- pqDisplayRepresentationWidget respects this hint to put out
             a warning for the user before switching to this type of Representation.
             The user can then accept or reject the change.
             BUG #15117
        -->
        <WarnOnRepresentationChange value="Volume" />
      </Hints>
      <!-- End of UnstructuredGridRepresentation -->
    </PVRepresentationProxy>
  </ProxyGroup>
  <!-- File > Open for the thesis' and ZSweep's volume files (vtkMERayOFFReader, docs/formats.md). -->
  <ProxyGroup name="sources">
    <SourceProxy name="MERayOFFReader"
                 class="vtkMERayOFFReader"
                 label="meray OFF volume reader">
      <Documentation short_help="Reads an OFF-like volume file of the thesis and ZSweep.">
        Reads the OFF-like volume files of Pina's thesis and of ZSweep: vertex and cell counts,
        x y z and one or more scalars per vertex, 4 (tetrahedron) or 8 (hexahedron) zero-based
        vertex ids per cell, # comments and an optional OFF line. A malformed file gives one
        error naming its line and an empty output.
      </Documentation>
      <StringVectorProperty name="FileName"
                            command="SetFileName"
                            number_of_elements="1"
                            animateable="0"
                            panel_visibility="never">
        <FileListDomain name="files" />
        <Documentation>The volume file to read.</Documentation>
      </StringVectorProperty>
      <Hints>
        <ReaderFactory extensions="off"
                       file_description="Volume files of the thesis and ZSweep" />
      </Hints>
    </SourceProxy>
  </ProxyGroup>
</ServerManagerConfiguration>
